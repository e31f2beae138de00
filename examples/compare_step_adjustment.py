"""walk_push_lateral with and without step adjustment, side by side in one plot: the lateral DCM
and the feet, and the pelvis height (which drops when the robot falls).

    python examples/compare_step_adjustment.py [--duration 7] [--out compare_step_adjustment.png]
"""

import argparse
import dataclasses

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import dcm_drake  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=7.0, help="simulated seconds (the push is at 4.85 s)")
    parser.add_argument("--out", default="compare_step_adjustment.png")
    args = parser.parse_args()

    base = dcm_drake.load_scenario("walk_push_lateral")
    results = {on: dcm_drake.simulate(dataclasses.replace(base, step_adjustment=on), duration_s=args.duration)
               for on in (True, False)}
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for on, result in results.items():
        label = "with step adjustment" if on else "without"
        colour = "tab:blue" if on else "tab:red"
        ax = axes[0]
        ax.plot(result.times, result.logs["dcm"][:, 1], color=colour, label=f"DCM y, {label}")
        ax.plot(result.times, result.sole_positions("left")[:, 1], color=colour, ls=":", lw=0.8, label=f"left sole y, {label}")
        axes[1].plot(result.times, result.body_positions("pelvis")[:, 2], color=colour, label=label)
        state = f"fell at {result.fall_time_s:.2f} s" if result.fell else "did not fall"
        print(f"{label}: {state}")
    for push in base.pushes:
        for ax in axes:
            ax.axvspan(push.start_s, push.start_s + push.duration_s, color="orange", alpha=0.3)
    axes[0].set_ylabel("y [m]")
    axes[0].legend(fontsize=8)
    axes[1].set_ylabel("pelvis height [m]")
    axes[1].set_xlabel("t [s]")
    axes[1].legend(fontsize=8)
    axes[0].set_title("walk_push_lateral: 25 N s sideways at the pelvis (shaded)")
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
