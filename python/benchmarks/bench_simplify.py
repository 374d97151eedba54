"""simplify from Python against the CLI's stage time, on the same 4M-triangle input to 500 triangles.

    python python/benchmarks/bench_simplify.py [--lodbake target/release/lodbake] [--triangles N]

Build both the same way for a fair figure (`cargo build --release -p lodbake` and a release wheel,
`pip install ./python`). Prints each run and the ratio of the Python call's wall time (argument checks,
GIL release, array conversion included) to the CLI's own "seconds" for the stage (file reading and
writing excluded); the goal is a ratio within 1.05.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import subprocess
import tempfile
import time

import lodbake


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lodbake", default="target/release/lodbake", help="the CLI binary")
    parser.add_argument("--triangles", type=int, default=4_000_000)
    parser.add_argument("--target", type=int, default=500)
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()

    high = lodbake.generate_bumpy_sphere(args.triangles)
    with tempfile.TemporaryDirectory() as folder:
        ply = pathlib.Path(folder) / "high.ply"
        lodbake.save(ply, high)
        # Simplified from the file both ways: the same input bits.
        high = lodbake.load(ply)
        cli, python = [], []
        for run in range(args.runs):
            done = subprocess.run(
                [args.lodbake, "--json", "--quiet", "simplify", str(ply), "-o", str(pathlib.Path(folder) / "low.ply"),
                 "--target", str(args.target)],
                check=True, capture_output=True, text=True,
            )
            cli.append(json.loads(done.stdout)["levels"][0]["simplify"]["seconds"])
            start = time.perf_counter()
            low, report = lodbake.simplify(high.positions, high.indices, target=args.target)
            python.append(time.perf_counter() - start)
            print(f"run {run}: CLI stage {cli[-1]:.3f} s, Python call {python[-1]:.3f} s "
                  f"(stage inside it {report['seconds']:.3f} s), {report['output_triangles']} triangles")
    print(f"best of {args.runs}: CLI stage {min(cli):.3f} s, Python {min(python):.3f} s, "
          f"ratio {min(python) / min(cli):.3f} (goal <= 1.05)")


if __name__ == "__main__":
    main()
