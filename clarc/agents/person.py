"""The Person agent's perception: vision finds the patient; the DSR follows.

Every perception cycle (``period`` seconds of the runtime's clock) it reads a
camera frame and gives it to the detector; the detector reports
``person_seen`` / ``person_lost`` (debounced), which the grammar's rules turn
into ``robot -is_with-> person`` or ``robot -lost-> person``. While the
patient is seen, the agent keeps ``world -RT-> person`` and the distance up
to date from the detection (a perception, written straight into the DSR).
"""

from __future__ import annotations

import math
from clarc.agents.runtime import Agent, AgentRunner
from clarc.dsr.errors import DSRError
from clarc.grammar.model import Grammar
from hal.base import Event
from hal.capabilities import FrameSource, PersonDetector, require


def make_person(grammar: Grammar, camera: FrameSource, vision: PersonDetector, *,
                period: float = 0.5, robot: str = "robot", person: str = "person",
                world: str = "world") -> Agent:
    def tick(runner: AgentRunner) -> None:
        frame = camera.read()
        if frame is not None:
            vision.observe(frame)
        runner.runtime.scheduler.after(period, lambda: tick(runner))

    def setup(runner: AgentRunner) -> None:
        require(camera, FrameSource, role="camera", needed_by="the Person agent looks through it")
        require(vision, PersonDetector, role="vision",
                needed_by="the Person agent finds the patient with it")
        runner.runtime.attach_device("vision", vision)
        runner.runtime.scheduler.soon(lambda: tick(runner))

    def on_event(runner: AgentRunner, event: Event) -> None:
        if event.name not in ("person_seen", "person_moved"):
            return
        g = runner.runtime.graph
        if person not in g or robot not in g or world not in g:
            return
        d = float(event.args.get("distance", 0.0))
        bearing = float(event.args.get("bearing", 0.0))
        try:
            # The person in the robot's frame, then in the world's (the RT tree's root).
            x, y, _ = g.transform_point(world, robot, [d * math.cos(bearing), d * math.sin(bearing), 0.0])
            with g.transaction(agent="person"):
                parent = g.rt_parent(person)
                if parent is not None and parent != world:
                    g.delete_edge(parent, person, "RT")
                g.insert_or_assign_edge(world, person, "RT", translation=[x, y, 0.0],
                                        rotation=[0.0, 0.0, 0.0])
                g.update_node(person, distance=round(d, 3))
        except DSRError:
            pass  # no RT chain yet (the robot is not placed): the symbolic state still follows

    return Agent("person", grammar, {}, listens=("vision",), devices={"camera": camera, "vision": vision},
                 setup=setup, on_event=on_event)
