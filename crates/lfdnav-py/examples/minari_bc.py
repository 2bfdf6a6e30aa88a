"""Behaviour cloning from a Minari dataset: load it, fit lfdnav.RandomForestClassifier on its
(observation, action) pairs, score it with lfdnav.evaluate.

    python crates/lfdnav-py/examples/minari_datasets.py --families train   # once
    python crates/lfdnav-py/examples/minari_bc.py [--dataset lfdnav/train/expert-v0] [--trees 100]

Prints the rows, the fit time, the success rate (TR) of lfdnav.evaluate on the paper's 80
validation routes and on the routes of the dataset's evaluation environment, and the mean return
there normalised by the dataset's reference scores (``minari.get_normalized_score``).
"""
import argparse
import time

import minari
import numpy as np

import lfdnav


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dataset", default="lfdnav/train/expert-v0")
    ap.add_argument("--trees", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    ds = minari.load_dataset(args.dataset)
    # Each observation but the last is the state the action was taken in.
    X = np.concatenate([ep.observations[:-1] for ep in ds.iterate_episodes()]).astype(np.float32)
    y = np.concatenate([ep.actions for ep in ds.iterate_episodes()]).astype(np.int64)
    t0 = time.perf_counter()
    rf = lfdnav.RandomForestClassifier(n_estimators=args.trees, random_state=args.seed).fit(X, y)
    fit = time.perf_counter() - t0
    print(f"{args.dataset}: {ds.total_episodes} episodes, {len(y)} rows; fit {args.trees} trees in {fit:.1f} s")
    print(f"TR on the 80 validation routes (lfdnav.evaluate): {lfdnav.evaluate(rf)['tr']:.2f} %")
    env = ds.recover_environment(eval_env=True)
    nav = env.unwrapped
    print(f"TR on {env.spec.id} ({len(nav.mapset.routes)} routes): {lfdnav.evaluate(rf, nav.mapset)['tr']:.2f} %")
    returns = np.array([t["rews"].sum() for t in lfdnav.rollouts(rf, env, seed=args.seed)])
    score = minari.get_normalized_score(ds, returns).mean()
    print(f"mean return {returns.mean():.3f} on {env.spec.id}, normalised score {score:.3f} "
          f"(0 = random {ds.storage.metadata['ref_min_score']:.3f}, 1 = expert {ds.storage.metadata['ref_max_score']:.3f})")


if __name__ == "__main__":
    main()
