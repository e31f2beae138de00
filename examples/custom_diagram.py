"""The walking diagram inside your own DiagramBuilder: your own LeafSystem (a scripted push
schedule on the diagram's ``applied_force`` input), LogVectorOutput loggers, a Simulator, a plot.

    python examples/custom_diagram.py [--duration 4] [--out custom_diagram.png]
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from pydrake.systems.analysis import Simulator  # noqa: E402
from pydrake.systems.framework import DiagramBuilder, LeafSystem  # noqa: E402
from pydrake.systems.primitives import LogVectorOutput  # noqa: E402

import dcm_drake  # noqa: E402


class PushSchedule(LeafSystem):
    """A force on the pelvis [N, world] from a list of (start [s], duration [s], force (3,))."""

    def __init__(self, schedule):
        super().__init__()
        self._schedule = [(float(t0), float(length), np.asarray(force, dtype=float)) for t0, length, force in schedule]
        self.DeclareVectorOutputPort("force", 3, self._calc, {self.time_ticket()})

    def _calc(self, context, output):
        t = context.get_time()
        output.SetFromVector(sum((force for t0, length, force in self._schedule if t0 <= t < t0 + length), np.zeros(3)))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=4.0)
    parser.add_argument("--out", default="custom_diagram.png")
    args = parser.parse_args()

    scenario = dcm_drake.load_scenario("stand")
    builder = DiagramBuilder()
    walking = builder.AddNamedSystem("walking", dcm_drake.build_walking_diagram(scenario))
    # Two pushes of 10 N s: forward at 0.5 s, to the left at 1.5 s.
    pushes = builder.AddNamedSystem("my_pushes", PushSchedule([(0.5, 0.1, [100.0, 0, 0]), (1.5, 0.1, [0, 100.0, 0])]))
    builder.Connect(pushes.get_output_port(), walking.GetInputPort("applied_force"))
    loggers = {name: LogVectorOutput(walking.GetOutputPort(name), builder, 1e-3)
               for name in ("dcm", "dcm_ref", "vrp_cmd", "com", "push_force")}
    diagram = builder.Build()

    simulator = Simulator(diagram)
    simulator.AdvanceTo(args.duration)
    context = simulator.get_context()
    logs = {name: logger.FindLog(context) for name, logger in loggers.items()}
    t = logs["dcm"].sample_times()

    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for k, ax in enumerate(axes[:2]):
        for name, style in (("dcm", "r-"), ("dcm_ref", "k--"), ("vrp_cmd", "g-"), ("com", "b-")):
            ax.plot(t, logs[name].data()[k], style, lw=1, label=name)
        ax.set_ylabel(f"{'xy'[k]} [m]")
    axes[0].legend(ncol=4, fontsize=8)
    axes[2].plot(t, logs["push_force"].data()[:2].T)
    axes[2].set_ylabel("push [N]")
    axes[2].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    impulse = logs["push_force"].data().sum(axis=1) * 1e-3
    print(f"wrote {args.out}: {t[-1]:.2f} s simulated, pushes {impulse.round(2)} N s, "
          f"final DCM error {np.linalg.norm(logs['dcm'].data()[:2, -1] - logs['dcm_ref'].data()[:2, -1]) * 100:.2f} cm")


if __name__ == "__main__":
    main()
