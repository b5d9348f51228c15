"""Write the gate files: results.json of every shipped problem, as solved by this checkout.

Run once before a refactor (``python tests/data/gate/make_gate.py``); the gate test then solves
every shipped problem again and compares key by key. Generated at commit c6087f0 (before the
issue-15 refactor), so the files are studio's own output *before* the change, not after it.

Regenerated once for issue 16, after checking key by key against the c6087f0 files that the
only differences were new keys (hom.gain, hom.form, problem.plant.state_space) and one new
reduction note ("the GA alone ... is worse than balanced truncation ...") on the eight
problems where the GA alone loses to balanced truncation: every number was unchanged. Then
routh_ks3, servo_integrator and shamash8 once more for a second new note ("IPOPT was not
started from ga: its error is more than 10x that of the best start"), numbers unchanged.
"""

import gzip
import json
import sys
from pathlib import Path

import studio

HERE = Path(__file__).parent
ROOT = HERE.parents[2]


def main(names=None) -> None:
    for path in sorted((ROOT / "problems").glob("*.yaml")):
        if names and path.stem not in names:
            continue
        data = studio.solve(path).to_dict()
        text = json.dumps(data, indent=None, sort_keys=True, allow_nan=False)
        with gzip.open(HERE / f"{path.stem}.json.gz", "wt", encoding="utf-8", compresslevel=9) as handle:
            handle.write(text)
        print(path.stem, len(text))


if __name__ == "__main__":
    main(sys.argv[1:])
