"""The CogniDrive agent: drives the robot base to a place and keeps its pose in the DSR.

``drive(place)`` reads the place's pose in the world frame from the DSR's RT
tree, sends the base there and waits; while the base moves, the agent's
perception writes ``world -RT-> robot`` from the base's pose; ``arrived``
ends the action, ``blocked`` fails it.
"""

from __future__ import annotations

import math
from clarc.agents.runtime import ActionContext, ActionFailed, Agent, AgentRunner, Waiting
from clarc.dsr.geometry import euler_xyz
from clarc.grammar.model import Grammar
from hal.base import Event
from hal.capabilities import Drivable, PoseHistory, has, require


def make_cognidrive(grammar: Grammar, base: Drivable, *, robot: str = "robot",
                    world: str = "world") -> Agent:
    def drive(ctx: ActionContext, place: str) -> Waiting:
        m = ctx.graph.transform(world, place)
        _, _, theta = euler_xyz(m[:3, :3])
        base.go_to(float(m[0, 3]), float(m[1, 3]), float(theta))  # it reports as it goes
        return Waiting(cancel=base.stop)

    def setup(runner: AgentRunner) -> None:
        require(base, Drivable, role="base", needed_by="CogniDrive drives the robot with it")
        runner.runtime.attach_device("base", base)

    def pose(event: Event) -> tuple[float, float, float]:
        """Where the base was when the event happened (now, for a base that only knows now)."""
        return base.pose_at(event.time) if has(base, PoseHistory) else base.pose

    def on_event(runner: AgentRunner, event: Event) -> None:
        g = runner.runtime.graph
        if event.name in ("progress", "arrived", "stopped", "blocked") and robot in g:
            x, y, theta = pose(event)
            parent = g.rt_parent(robot)
            if parent == world:
                g.update_edge(world, robot, "RT", translation=[x, y, 0.0],
                              rotation=[0.0, 0.0, float(math.remainder(theta, 2 * math.pi))])
        for ctx in runner.running_actions("drive"):
            if event.name == "arrived":
                ctx.complete(event.args)
            elif event.name == "blocked":
                ctx.fail(ActionFailed(f"the base is blocked: {event.args}"))

    return Agent("cognidrive", grammar, {"drive": drive}, listens=("base",),
                 devices={"base": base}, setup=setup, on_event=on_event)
