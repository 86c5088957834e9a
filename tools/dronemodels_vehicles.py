"""Write the vehicle presets of drone-models' identified Crazyflies (``src/quadtrack/model/identified.py``)
from the installed drone-models, converted by ``quadtrack.adapters.dronemodels.vehicle_record``.

    pip install 'quadtrack[dronemodels]'
    python tools/dronemodels_vehicles.py

The base install reads the written numbers and needs no drone-models; ``tests/test_dronemodels.py``
checks them against a fresh conversion when drone-models is installed.
"""

import subprocess
import sys
from pathlib import Path

from quadtrack.adapters import dronemodels

TARGET = Path(__file__).resolve().parents[1] / "src" / "quadtrack" / "model" / "identified.py"

HEADER = '''"""The four Crazyflies of drone-models {version} (``drone_models/data/params.toml``), identified from flight
data, as vehicle presets: written by ``tools/dronemodels_vehicles.py`` (``adapters.dronemodels.vehicle_record``
gives the mapping; docs/vehicles.md states it and what it leaves out). Do not edit by hand."""

'''


def _record(name: str, record: dict) -> str:
    lines = [f"{name.upper()} = {{"]
    lines += [f'    "{k}": {record[k]!r},' for k in ("mass", "ix", "iy", "iz", "arm")]
    for table in ("rotors", "aero"):
        lines.append(f'    "{table}": {{')
        lines += [f'        "{k}": {v!r},' for k, v in record[table].items()]
        lines.append("    },")
    return "\n".join(lines + ["}"])


def main() -> None:
    version = dronemodels.installed_version()
    if version != dronemodels.VERSION:
        sys.exit(
            f"drone-models {version} installed; the adapter maps {dronemodels.VERSION}: check its parameters first"
        )
    blocks = [_record(n, dronemodels.vehicle_record(dronemodels.parameters(n))) for n in dronemodels.NAMES]
    table = ", ".join(f'"{n}": {n.upper()}' for n in dronemodels.NAMES)
    text = HEADER.format(version=version) + "\n\n".join(blocks)
    text += f'\n\nIDENTIFIED = {{{table}}}\n"""The presets by drone-models\' names."""\n'
    TARGET.write_text(text)
    subprocess.run([sys.executable, "-m", "ruff", "format", str(TARGET)], check=False)
    print(f"wrote {TARGET} from drone-models {version}")


if __name__ == "__main__":
    main()
