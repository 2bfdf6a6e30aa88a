"""Times lfdnav.to_minari on about 1 M steps of the expert (a benchmark, not a test).

    python crates/lfdnav-py/bench/minari_export.py [--steps 1000000] [--family validation]

Writes into a temporary MINARI_DATASETS_PATH (removed afterwards) and prints the episodes, the
steps, the wall time of the whole export (rollouts, reference scores, buffers, Minari's
create_dataset_from_buffers, the rename) and the dataset's size on disk.
"""
import argparse
import os
import shutil
import tempfile
import time
import warnings

import lfdnav


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=1_000_000, help="about this many steps (default 1,000,000)")
    ap.add_argument("--family", default="validation", help="map family (default validation)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    probe = lfdnav.rollouts("expert", lfdnav.family_maps(args.family), seed=args.seed, sonar_sigma=0.1, slip=0.1,
                           detect_loops=False)
    per_episode = sum(len(t["acts"]) for t in probe) / len(probe)
    episodes = max(1, round(args.steps / per_episode))
    tmp = tempfile.mkdtemp(prefix="lfdnav-bench-")
    os.environ["MINARI_DATASETS_PATH"] = tmp
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # Minari's warning about the missing author_email
            t0 = time.perf_counter()
            ds = lfdnav.to_minari(f"bench/{args.family}/expert-v0", "expert", args.family, episodes=episodes,
                                  seed=args.seed, sonar_sigma=0.1, slip=0.1)
            wall = time.perf_counter() - t0
        size = sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(tmp) for f in fs)
        print(f"family {args.family}: {ds.total_episodes} episodes, {ds.total_steps} steps "
              f"(sonar_sigma 0.1, slip 0.1) exported in {wall:.2f} s "
              f"({ds.total_steps / wall / 1e3:.0f} k steps/s), {size / 2**20:.1f} MiB on disk, {os.cpu_count()} CPUs")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
