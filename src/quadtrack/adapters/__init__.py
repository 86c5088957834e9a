"""quadtrack beside other simulators: ``adapters.rotorpy`` flies its controllers in RotorPy
(``pip install 'quadtrack[crosscheck]'``); ``adapters.dronemodels`` converts drone-models' identified
Crazyflies and integrates its first-principles dynamics (``pip install 'quadtrack[dronemodels]'``)."""
