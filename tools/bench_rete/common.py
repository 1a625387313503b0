"""What the workloads share: the configuration, the comparison engines found, the log."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from tools._bench_common import dist_description, dist_version

ROOT = Path(__file__).resolve().parents[2]
PHASES = ("assert", "retract", "modify")
DEFAULT_SIZES = "1000,5000,20000,100000"
DEFAULT_GUESTS = "16,32,64"


# ======================================================================= setup


@dataclass
class Config:
    sizes: list[int]
    guests: list[int]
    changes: int
    graph_nodes: int
    experta_max: int
    experta_guests_max: int
    naive_max: int
    naive_budget: float
    naive_samples: int
    memory: bool
    workloads: str
    seed: int
    quick: bool


@dataclass
class Backends:
    """Which comparison engines can run, and why not."""

    clips: Any = None
    clips_reason: str = ""
    experta: Any = None
    experta_reason: str = ""
    networkx: Any = None


def probe_backends() -> Backends:
    b = Backends()
    try:
        import clips
        env = clips.Environment()
        env.build("(deftemplate t (slot a))")
        env.find_template("t").assert_fact(a=1)
        b.clips = clips
    except Exception as e:  # any failure means the column is unavailable, with its reason
        b.clips_reason = f"{type(e).__name__}: {e}"
    try:
        import experta as ex

        class F(ex.Fact):
            pass

        class Smoke(ex.KnowledgeEngine):
            @ex.Rule(F(a=ex.MATCH.a), F(b=ex.MATCH.a))
            def r(self, a: Any) -> None:
                pass
        k = Smoke()
        k.reset()
        k.declare(F(a=1))
        k.declare(F(b=1))
        if len(k.agenda.activations) != 1:
            raise RuntimeError("smoke rule did not activate")
        b.experta = ex
    except Exception as e:
        b.experta_reason = f"{type(e).__name__}: {e}"
    try:
        import networkx
        b.networkx = networkx
    except ImportError:
        pass
    return b


def versions(b: Backends) -> dict[str, Any]:
    clips_c = re.search(r"CLIPS[_ ]+(\d+\.\d+)", dist_description("clipspy"))
    return {"clarc": dist_version("clarc"), "clipspy": dist_version("clipspy"),
            "clips": clips_c.group(1) if clips_c else None,
            "experta": dist_version("experta") if b.experta else None,
            "experta_reason": b.experta_reason, "clips_reason": b.clips_reason,
            "networkx": dist_version("networkx"), "frozendict": dist_version("frozendict")}


Log = Callable[[str], None]
