"""quadtrack's controllers in other simulators: ``adapters.rotorpy`` flies them in RotorPy
(``pip install 'quadtrack[crosscheck]'``)."""
