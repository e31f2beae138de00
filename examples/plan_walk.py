"""Plots a standing -> walking -> standing plan like the paper's Fig. 1.

VRP, DCM and CoM references against time (x, y, z), and a 3-D view with the footsteps.

    python examples/plan_walk.py [--out plan_walk.png] [--steps 6] [--order 5]
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dcm_drake import plan_walk  # noqa: E402

FOOT_LENGTH, FOOT_WIDTH = 0.22, 0.11


def foot_outline(step):
    corners = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1], [1, 1]]) * [FOOT_LENGTH / 2, FOOT_WIDTH / 2]
    return np.array([step.to_world([x, y, 0.0]) for x, y in corners])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="plan_walk.png")
    parser.add_argument("--steps", type=int, default=6)
    parser.add_argument("--order", type=int, default=5, choices=(0, 1, 3, 5))
    parser.add_argument("--step-length", type=float, default=0.25)
    parser.add_argument("--step-height", type=float, default=0.05)
    args = parser.parse_args()

    plan = plan_walk(args.steps, step_length=args.step_length, step_height=args.step_height, order=args.order)
    traj = plan.trajectory
    t = np.linspace(-0.5, traj.duration + 1.0, 2000)
    vrp, dcm, com = traj.vrp(t), traj.dcm(t), traj.com(t)

    fig = plt.figure(figsize=(13, 8))
    for k, label in enumerate("xyz"):
        ax = fig.add_subplot(3, 2, 2 * k + 1)
        ax.plot(t, vrp[:, k], "g", label="VRP")
        ax.plot(t, dcm[:, k], "r", label="DCM")
        ax.plot(t, com[:, k], "b--", label="CoM")
        ax.plot(traj.phase_start_times, traj.vrp_waypoints[:, k], "g.", ms=6, label="VRP waypoints")
        for phase in plan.contact_schedule:
            if phase.support != "double":
                ax.axvspan(phase.start_s, phase.end_s, color="0.92", lw=0)
        ax.set_ylabel(f"{label} [m]")
        if k == 0:
            ax.legend(loc="upper left", fontsize=8)
            ax.set_title(f"{args.steps} steps, order {args.order} (grey: single support)")
    ax.set_xlabel("t [s]")

    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    for step in (*plan.initial_feet.values(), *plan.footsteps):
        outline = foot_outline(step)
        ax3.plot(*outline.T, color="tab:blue" if step.side == "left" else "tab:orange")
    ax3.plot(*vrp.T, "g", label="VRP")
    ax3.plot(*dcm.T, "r", label="DCM")
    ax3.plot(*com.T, "b--", label="CoM")
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    ax3.legend()
    ax3.set_box_aspect((np.ptp(vrp[:, 0]) + 0.3, 0.5, 1.2))
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}: {len(plan.footsteps)} footsteps, {traj.duration:.2f} s")


if __name__ == "__main__":
    main()
