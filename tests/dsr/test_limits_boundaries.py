"""A data file of exactly MAX_FILE_BYTES is read; one byte more is refused."""

from __future__ import annotations

from pathlib import Path

import pytest

from clarc.dsr import limits
from clarc.dsr.source import YAMLSourceError, read_source


def test_a_file_of_exactly_the_limit_is_read(tmp_path: Path) -> None:
    f = tmp_path / "full.yaml"
    f.write_bytes(b"a: 1\n#" + b"x" * (limits.MAX_FILE_BYTES - 7) + b"\n")
    assert f.stat().st_size == limits.MAX_FILE_BYTES
    assert len(read_source(f)) == limits.MAX_FILE_BYTES


def test_one_byte_more_is_refused(tmp_path: Path) -> None:
    f = tmp_path / "over.yaml"
    f.write_bytes(b"a: 1\n#" + b"x" * (limits.MAX_FILE_BYTES - 6) + b"\n")
    with pytest.raises(YAMLSourceError, match="larger than 1,048,576 bytes"):
        read_source(f)
