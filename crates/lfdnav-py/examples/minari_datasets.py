"""Writes the reference Minari datasets: the A* expert's and the replanner's episodes on each
lfdnav map family, and a learned policy's when given one.

    pip install 'lfdnav[minari]'
    python crates/lfdnav-py/examples/minari_datasets.py [--families validation,rooms,narrow,paper106]
        [--policies expert,replan] [--model D/model.json [--model-name dagger]] [--seed 0]
        [--episodes N] [--overwrite] [--author-email you@example.org]

``--model`` adds a model file's datasets (``lfdnav dagger --out D`` writes ``D/model.json``: by
default DAgger taught by the replanner on the ``full`` feature set, the best learned policy
measured), ids ``lfdnav/<family>/<model-name>-v0``, on the feature set the file records.

The default families are all of ``lfdnav.ENV_IDS`` (``train``'s 12,000 episodes and
``paper424``'s maps take the longest).

Dataset ids ``lfdnav/<family>/<policy>-v0`` (policies ``expert``, ``replan``) in Minari's
datasets folder (``$MINARI_DATASETS_PATH``,
else ``~/.minari/datasets``); one episode per route unless ``--episodes``; default sensors (no
sonar noise, no slip). Prints one line per dataset: episodes, steps, size on disk, reference
scores and the export time (the table in ``docs/minari.md``).

The replanner is the one ``lfdnav.rollouts("replan")`` drives: A* replanning on the map the
sonars have shown, each episode with its own sensed map.
"""
import argparse
import time
import warnings

import lfdnav


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--families", default=",".join(lfdnav.family_names()),
                    help="comma-separated families (default: %(default)s)")
    ap.add_argument("--policies", default="expert,replan", help="comma-separated (default: %(default)s)")
    ap.add_argument("--model", default=None, help="a model file whose datasets to add (e.g. D/model.json)")
    ap.add_argument("--model-name", default="dagger", help="its datasets' policy name (default: %(default)s)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--episodes", type=int, default=None, help="episodes per dataset (default: one per route)")
    ap.add_argument("--overwrite", action="store_true", help="replace existing datasets")
    ap.add_argument("--author", default="lfdnav developers")
    ap.add_argument("--author-email", default=None)
    ap.add_argument("--code-permalink", default=None, help="recorded in the datasets only when given")
    args = ap.parse_args()
    print("| dataset | eval env | episodes | steps | size (MB) | ref_min_score (random) | ref_max_score (expert) | export (s) |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    # (name, policy, feature set) per dataset of a family.
    drivers = [(p, p, "paper") for p in args.policies.split(",") if p]
    if args.model:
        model = lfdnav.load_model(args.model)
        drivers.append((args.model_name, model, model.features or "paper"))
    for family in args.families.split(","):
        for name, policy, features in drivers:
            t0 = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # Minari's warnings about unset author fields
                ds = lfdnav.to_minari(f"lfdnav/{family}/{name}-v0", policy, family, episodes=args.episodes,
                                      seed=args.seed, features=features, overwrite=args.overwrite,
                                      author=args.author, author_email=args.author_email,
                                      code_permalink=args.code_permalink)
            wall = time.perf_counter() - t0
            md = ds.storage.metadata
            print(f"| {md['dataset_id']} | {lfdnav.ENV_IDS[family]} | {ds.total_episodes} | {ds.total_steps} | "
                  f"{md['dataset_size']} | {md['ref_min_score']:.3f} | {md['ref_max_score']:.3f} | {wall:.1f} |")


if __name__ == "__main__":
    main()
