"""What a person reads off ``clarc show`` and ``clarc replay``: the listing, --only, the picture.

Pictures are checked for what a reader relies on (their pixel size fits a
screen, the RT root is on top, like nodes are grouped and the caption says
what was left out), never pixel by pixel.
"""

from __future__ import annotations

import os
import stat
import threading
from pathlib import Path

import pytest
from PIL import Image

from clarc.dsr import DSRGraph, loads_snapshot
from clarc.dsr.draw import MAX_SIZE, draw, families, layers, layout
from clarc.dsr.listing import number, parse_only, select, to_dot, to_listing, value_text

SCENE = """\
dsr: 1
nodes:
  world:    {type: world}
  robot:    {type: robot, attrs: {name: "CLARC", battery: 0.8123456}}
  person:   {type: person, attrs: {name: "Carlos", distance: 1.485, visible: true}}
  speaking: {type: status, attrs: {kind: "speaking"}}
  test:     {type: test, attrs: {protocol: "barthel",
             intro: "I am going to ask you some questions about your daily activities, one by one."}}
  feeding:  {type: item, attrs: {id: "feeding", status: "asking"}}
  feeding_1: {type: option, attrs: {index: 1, score: 0}}
  feeding_2: {type: option, attrs: {index: 2, score: 5}}
edges:
  - world -RT-> robot   {translation: [0, 0, 0], rotation: [0, 0, 0]}
  - world -RT-> person  {translation: [2.4850000000000003, 1.0, 0.0], rotation: [0, 0, 3.14159]}
  - robot -is_not-> speaking
  - robot -is_with-> person {since: 12.3456789}
  - person -performs-> test
  - test -has-> feeding
  - test -current-> feeding
  - feeding -has-> feeding_1
  - feeding -has-> feeding_2
"""


def scene() -> DSRGraph:
    return loads_snapshot(SCENE)


def barthel_like(items: int = 10, steps: int = 25) -> DSRGraph:
    """The DSR at the end of a Barthel session: its shape and size (82 nodes, 108 edges)."""
    g = DSRGraph()
    with g.transaction():
        for name, type_ in [("world", "world"), ("room1", "room"), ("robot", "robot"), ("person", "person"),
                            ("clinician", "clinician"), ("test", "test"), ("part", "test_part"), ("plan", "plan")]:
            g.insert_node(name, type_, {"name": name})
        g.insert_or_assign_edge("world", "room1", "RT", {"translation": [0.0, 0.0, 0.0]})
        g.insert_or_assign_edge("room1", "robot", "RT", {"translation": [1.0, 1.0, 0.0]})
        g.insert_or_assign_edge("world", "person", "RT", {"translation": [2.4850000000000003, 1.0, 0.0]})
        for src, label, dst in [("robot", "in", "room1"), ("person", "in", "room1"), ("clinician", "in", "room1"),
                                ("robot", "is_with", "person"), ("person", "performs", "test"),
                                ("clinician", "supervises", "test"), ("test", "is_in", "part"),
                                ("test", "follows", "plan")]:
            g.insert_or_assign_edge(src, dst, label)
        for kind in ("speaking", "answer", "help", "recording", "moving"):
            g.insert_node(kind, "status", {"kind": kind})
        g.insert_or_assign_edge("robot", "moving", "is_not")
        g.insert_or_assign_edge("robot", "recording", "is")
        g.insert_or_assign_edge("robot", "speaking", "finish")
        g.insert_or_assign_edge("robot", "clinician", "notified", {"message": "Carlos has finished."})
        for device in ("panel", "tablet", "camera", "base"):
            g.insert_node(device, "device", {"kind": device, "state": "ready"})
            g.insert_or_assign_edge("robot", device, "uses")
        for i in range(items):
            item = f"item{i}"
            g.insert_node(item, "item", {"id": item, "order": i + 1, "status": "answered", "score": 5})
            g.insert_or_assign_edge("test", item, "has")
            for k in range(1, 4):
                g.insert_node(f"{item}_{k}", "option", {"index": k, "score": 5 * (k - 1)})
                g.insert_or_assign_edge(item, f"{item}_{k}", "has")
        for k in range(1, steps + 1):
            g.insert_node(f"plan_step_{k}", "plan_action", {"action": "ask", "t": k})
            g.insert_or_assign_edge("plan", f"plan_step_{k}", "step", {"index": k, "state": "done"})
            if k > 1:
                g.insert_or_assign_edge(f"plan_step_{k - 1}", f"plan_step_{k}", "next")
    return g


# ----------------------------------------------------------------- numbers ---


def test_numbers_are_rounded_to_three_significant_digits():
    assert number(2.4850000000000003) == "2.49"
    assert number(1.485) == "1.49"  # as a person rounds it, not as the binary float does
    assert (number(0.0), number(-0.0), number(1.0), number(3.14159)) == ("0", "0", "1", "3.14")
    assert (number(1234.56), number(0.000123456), number(12.3456789)) == ("1235", "0.000123", "12.3")
    assert value_text([2.4850000000000003, 1.0, 0.0]) == "[2.49, 1, 0]"
    assert value_text(True) == "true" and value_text("a\nb") == '"a\\nb"'


def test_long_values_are_cut_in_whole_elements():
    assert value_text("x" * 100, 20) == '"' + "x" * 19 + '…"'
    assert value_text(list(range(100)), 30) == "[0, 1, 2, 3, 4, 5, 6, … 93 more]"
    assert value_text(list(range(100))).endswith("98, 99]")  # uncut without a limit


# ----------------------------------------------------------------- listing ---


def test_the_listing_has_every_attribute_rounded_and_aligned():
    text = to_listing(scene(), width=100)
    lines = text.splitlines()
    assert "    person (person)  at [2.49, 1, 0]" in lines
    [robot] = [ln for ln in lines if ln.startswith("  robot      robot")]
    [person] = [ln for ln in lines if ln.startswith("  person     person")]
    assert 'name="CLARC" battery=0.812' in robot
    assert 'name="Carlos" distance=1.49 visible=true' in person
    assert robot.index("name=") == person.index("name=")  # one column for the attributes
    [edge] = [ln for ln in lines if "-RT-> person" in ln]
    assert "translation=[2.49, 1, 0] rotation=[0, 0, 3.14]" in edge
    assert any("robot -is_with-> person" in ln and "since=12.3" in ln for ln in lines)
    assert "2.4850000000000003" not in text and "Edges (9: 2 RT, 7 symbolic):" in text


def test_long_text_is_cut_unless_full_and_wrapped_under_its_column():
    cut = to_listing(scene(), width=80)
    assert 'intro="I am going to ask you some questions about your daily activ…"' in cut
    assert "--full prints them whole" in cut
    full = to_listing(scene(), full=True, width=80)
    assert "one by one." in full and "--full" not in full
    col = next(ln for ln in full.splitlines() if ln.startswith("  test ")).index("protocol=")
    continued = full.splitlines()[next(i for i, ln in enumerate(full.splitlines()) if ln.startswith("  test ")) + 1]
    assert continued.startswith(" " * col + "intro=")
    # A line wider than 80 holds one value too long to wrap, never two.
    assert all(len(ln) <= 80 or ln.split("  ")[-1].strip().count("=") == 1 for ln in cut.splitlines())


# ------------------------------------------------------------------- --only ---


def test_only_keeps_the_named_types_and_the_edges_between_them():
    g = select(scene(), parse_only(scene(), "person,test,item"))
    assert set(g.nodes) == {"person", "test", "feeding"}
    assert {(e.src, e.label, e.dst) for e in g.edges.values()} == {
        ("person", "performs", "test"), ("test", "has", "feeding"), ("test", "current", "feeding")}
    assert g.nodes["person"].attrs["distance"] == 1.485  # a copy, exact
    assert "speaking" in scene().nodes  # the original is not changed


def test_only_with_labels_keeps_those_edges_and_their_ends():
    g = select(scene(), parse_only(scene(), " RT , current "))
    assert set(g.nodes) == {"world", "robot", "person", "test", "feeding"}
    assert sorted(e.label for e in g.edges.values()) == ["RT", "RT", "current"]
    assert g.rt_parent("person") == "world"


def test_an_unknown_only_name_lists_the_known_ones():
    with pytest.raises(ValueError) as e:
        parse_only(scene(), "person,optoin")
    message = str(e.value)
    assert "'optoin' is no node type or edge label" in message and "did you mean 'option'" in message
    assert "types: item, option, person, robot, status, test, world" in message
    assert "edge labels: RT, current, has, is_not, is_with, performs" in message
    with pytest.raises(ValueError, match="a name is empty"):
        parse_only(scene(), "person,")


def test_only_accepts_the_ontologys_names_absent_from_the_graph(ontology):
    g = scene()
    g.ontology = ontology
    assert select(g, parse_only(g, "joint")).nodes == {}  # known, nothing of it now


# ---------------------------------------------------------------- the layout ---


def test_a_part_not_linked_to_the_rt_tree_starts_from_its_sources():
    g = select(scene(), parse_only(scene(), "person,test,item,option"))
    assert layers(g) == {"person": 0, "test": 1, "feeding": 2, "feeding_1": 3, "feeding_2": 3}


def test_families_are_like_nodes_hanging_from_the_same_nodes():
    found = {tuple(f) for f in families(barthel_like())}
    assert ("item0_1", "item0_2", "item0_3") in found and ("item9_1", "item9_2", "item9_3") in found
    assert ("answer", "help") in found  # the status tokens no edge reaches
    assert ("panel", "tablet", "camera", "base") in found
    assert tuple(f"plan_step_{k}" for k in range(1, 26)) in found  # their next chain is among themselves
    assert not any("item0" in f for f in found)  # each item has its own options: no family


def test_a_session_sized_graph_fits_a_screen_as_a_tree():
    g = barthel_like()
    assert (len(g.nodes), len(g.edges)) == (82, 108)
    lay = layout(g)
    assert lay.width <= MAX_SIZE[0] and lay.height <= MAX_SIZE[1]
    units = lay.units
    assert units["world"].y > units["room1"].y > units["robot"].y  # the RT tree, its root on top
    assert units["test"].y > units["item0"].y
    boxes = {key: u for key, u in units.items() if len(u.members) > 1}
    assert sum(len(u.members) for u in boxes.values() if u.type == "option") == 30
    assert any(u.type == "plan_action" and len(u.members) == 25 for u in boxes.values())
    assert "option ×30 in 10 boxes" in " ".join(lay.notes) and "plan_action ×25" in " ".join(lay.notes)
    assert sum(len(u.members) for u in units.values()) == 82  # grouped, nothing left out
    assert not any("Left out" in n for n in lay.notes)
    xs = sorted(u.x for u in units.values() if abs(u.y - units["item0"].y) < 1e-6)
    assert all(b - a >= lay.box_width for a, b in zip(xs, xs[1:]))  # boxes of a row never overlap
    labels = {label for _, _, label, _, _ in lay.edges}
    assert "RT [2.49, 1, 0]" in labels and "has" in labels


def test_a_small_graph_is_drawn_node_by_node_with_its_families_framed():
    lay = layout(scene())
    assert all(len(u.members) == 1 for u in lay.units.values())
    assert ["feeding_1", "feeding_2"] in lay.frames


def test_too_many_nodes_are_left_out_and_the_caption_says_which():
    g = DSRGraph()
    with g.transaction():
        g.insert_node("hub", "thing")
        for i in range(600):  # every one different: no family to group
            g.insert_node(f"n{i}", f"type{i % 7}", {"x": i})
            g.insert_or_assign_edge("hub" if i < 300 else f"n{i - 300}", f"n{i}", f"l{i}")
    lay = layout(g)
    drawn = sum(len(u.members) for u in lay.units.values())
    assert 1 < drawn < 601
    [note] = [n for n in lay.notes if n.startswith("Left out")]
    assert f"{601 - drawn} nodes" in note and "--only TYPE,LABEL" in note
    assert lay.width <= MAX_SIZE[0] and lay.height <= MAX_SIZE[1]


# ---------------------------------------------------------------- the files ---


def test_the_png_of_a_session_sized_graph_fits_1920_by_1080(tmp_path: Path):
    out = tmp_path / "dsr.png"
    draw(barthel_like(), out, title="end of session")
    width, height = Image.open(out).size
    assert 1000 < width <= 1920 and 400 < height <= 1080
    draw(barthel_like(), out, attrs=True)  # attributes in the boxes: still on one screen
    assert Image.open(out).size[0] <= 1920 and Image.open(out).size[1] <= 1080
    assert [p.name for p in tmp_path.iterdir()] == ["dsr.png"]  # no temporary file left


def test_svg_and_an_empty_graph(tmp_path: Path):
    draw(scene(), tmp_path / "g.svg", attrs=True)
    svg = (tmp_path / "g.svg").read_text()
    assert "<svg" in svg
    draw(DSRGraph(), tmp_path / "empty.png")
    assert Image.open(tmp_path / "empty.png").size[0] <= 1920


def test_a_failed_write_leaves_nothing_behind(tmp_path: Path):
    with pytest.raises(OSError):
        draw(scene(), tmp_path / "missing" / "g.png")
    with pytest.raises(ValueError, match="use .png, .svg, .pdf or .dot"):
        draw(scene(), tmp_path / "g.jpg")
    assert list(tmp_path.iterdir()) == []


def test_dot_with_attributes_rounds_them():
    dot = to_dot(scene(), attrs=True)
    assert '"person" [label="person\n(person)\nname=\\"Carlos\\"\ndistance=1.49\nvisible=true"' in dot
    assert '"robot" -> "person" [label="is_with\nsince=12.3"];' in dot
    assert 'label="RT [2.49, 1, 0]"' in dot
    assert 'name=\\"Carlos' not in to_dot(scene())


def test_a_link_is_followed_and_stays_a_link(tmp_path: Path):
    (tmp_path / "pics").mkdir()
    target = tmp_path / "pics" / "dsr.svg"
    target.write_text("an old picture")
    link = tmp_path / "latest.svg"
    link.symlink_to(target)
    draw(scene(), link)
    assert link.is_symlink() and "<svg" in target.read_text()
    dangling = tmp_path / "new.dot"
    dangling.symlink_to(tmp_path / "pics" / "made.dot")  # its target is created, as `>` does
    draw(scene(), dangling)
    assert dangling.is_symlink() and '"robot" -> "person"' in (tmp_path / "pics" / "made.dot").read_text()
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["dsr.svg", "latest.svg", "made.dot", "new.dot", "pics"]


def test_a_fifo_gets_the_whole_picture_and_stays_a_fifo(tmp_path: Path):
    fifo = tmp_path / "pipe.png"
    os.mkfifo(fifo)
    got: list[bytes] = []

    def read() -> None:
        with open(fifo, "rb") as f:
            got.append(f.read())

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    draw(scene(), fifo)
    reader.join(timeout=20)
    assert got and got[0].startswith(b"\x89PNG") and got[0].endswith(b"IEND\xaeB`\x82")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and [p.name for p in tmp_path.iterdir()] == ["pipe.png"]


def test_a_link_to_a_device_writes_into_it(tmp_path: Path):
    if not stat.S_ISCHR(os.stat("/dev/null").st_mode):
        pytest.skip("no /dev/null character device here")
    link = tmp_path / "discard.pdf"
    link.symlink_to("/dev/null")
    draw(scene(), link)
    assert link.is_symlink() and stat.S_ISCHR(os.stat("/dev/null").st_mode)
    with pytest.raises(OSError) as e:  # a folder behind the link: the message says so
        (tmp_path / "folder.png").symlink_to(tmp_path)
        draw(scene(), tmp_path / "folder.png")
    assert "it is a folder" in e.value.strerror
