"""``reindex`` decides completeness from the storage file: a reference bag whose MCAP file was
cut but whose metadata.yaml survived is recovered, or refused in one line, never "complete"."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml
from support import bag_info

REPO = Path(__file__).resolve().parents[3]
REFERENCE = REPO / "bags" / "planar_p2p_pid"  # one zstd chunk of 662 messages
MESSAGES = 662


def reference_copy(tmp_path: Path, name: str = "bag") -> Path:
    """A copy of the reference bag, metadata.yaml included."""
    bag = tmp_path / name
    shutil.copytree(REFERENCE, bag)
    return bag


def cut(bag: Path, size: int) -> Path:
    """Truncate the bag's MCAP file to ``size`` bytes (metadata.yaml kept); return the file."""
    (mcap,) = bag.glob("*.mcap")
    with open(mcap, "r+b") as stream:
        stream.truncate(size)
    return mcap


def record_offsets(mcap: Path) -> dict[int, list[tuple[int, int]]]:
    """(offset, total length) of each top-level record, by opcode."""
    from pkm_ros.bags.recovery import _records

    out: dict[int, list[tuple[int, int]]] = {}
    with open(mcap, "rb") as stream:
        for offset, opcode, body in _records(stream, 8):
            out.setdefault(opcode, []).append((offset, 9 + len(body)))
    return out


def reindex_cli(bag: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """``python -m pkm_ros.bags.recovery reindex BAG``: (status, stdout, stderr)."""
    from pkm_ros.bags.recovery import main

    status = main(["reindex", str(bag)])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def independent_count(mcap: Path) -> int:
    """Messages the mcap package's seeking reader (summary and indexes) yields."""
    from mcap.reader import make_reader

    with open(mcap, "rb") as stream:
        return sum(1 for _ in make_reader(stream).iter_messages())


def stamps(bag: Path) -> list[int]:
    """Bag times of every message, read back through rosbags."""
    from rosbags.rosbag2 import Reader

    with Reader(bag) as reader:
        return [t for _, t, _ in reader.messages()]


@pytest.mark.parametrize("where", ["rosbag2 metadata record", "last message index"])
def test_a_cut_summary_with_its_metadata_yaml_is_recovered_not_called_complete(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], where: str) -> None:
    """Cut after the chunk (in the close-time records or the message indexes): every message
    is recovered, the file is complete again and the metadata.yaml custom data is kept."""
    from pkm_ros.bags.mcap_format import OP_MESSAGE_INDEX, OP_METADATA
    from pkm_ros.bags.recovery import scan_mcap, summary_message_count

    bag = reference_copy(tmp_path)
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())
    meta["rosbag2_bagfile_information"]["custom_data"]["pkm/command_publishers"] = "controller"
    (bag / "metadata.yaml").write_text(yaml.safe_dump(meta))
    (mcap,) = bag.glob("*.mcap")
    records = record_offsets(mcap)
    offset, length = (records[OP_METADATA][-1] if where == "rosbag2 metadata record"
                      else records[OP_MESSAGE_INDEX][-1])
    cut(bag, offset + length // 2)
    assert summary_message_count(mcap) is None
    status, out, err = reindex_cli(bag, capsys)
    assert status == 0, err
    assert "complete" not in out + err
    assert f"recovered {MESSAGES} messages; metadata.yaml written" in out
    assert summary_message_count(mcap) == MESSAGES and scan_mcap(mcap).complete
    assert independent_count(mcap) == MESSAGES
    assert stamps(bag) == stamps(REFERENCE)
    info = bag_info(bag)
    assert info["message_count"] == MESSAGES
    assert info["custom_data"]["pkm/command_publishers"] == "controller"
    assert info["custom_data"]["pkm/robot"] == "planar2dof"


def test_a_file_cut_inside_its_only_chunk_is_refused_in_one_line_and_left_alone(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """No complete chunk is left of the messages metadata.yaml lists: one line, exit 2, the
    file and metadata.yaml unchanged."""
    from pkm_ros.bags.mcap_format import OP_CHUNK

    bag = reference_copy(tmp_path)
    (mcap,) = bag.glob("*.mcap")
    ((offset, length),) = record_offsets(mcap)[OP_CHUNK]
    cut(bag, offset + length // 2)
    before = (mcap.read_bytes(), (bag / "metadata.yaml").read_text())
    status, out, err = reindex_cli(bag, capsys)
    assert status == 2 and out == ""
    (line,) = err.strip().splitlines()
    assert "complete" not in line.replace("no complete chunk", "")
    assert line.startswith("python -m pkm_ros.bags.recovery: error: cannot reindex ")
    assert f"keeps no complete chunk of the {MESSAGES} messages metadata.yaml lists" in line
    assert (mcap.read_bytes(), (bag / "metadata.yaml").read_text()) == before


def test_a_multi_chunk_file_cut_mid_way_keeps_its_complete_chunks(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The reference messages in 4 KiB chunks, cut in the middle: the messages of the chunks
    before the cut come back, metadata.yaml is rewritten to that count."""
    from pkm_ros.bags import open_bag
    from pkm_ros.bags.contents import bag_topics, iter_raw
    from pkm_ros.bags.mcap_format import OP_CHUNK
    from pkm_ros.bags.reader import custom_data

    bag = tmp_path / "chunked"
    with open_bag(bag, "mcap", "zstd", custom_data(REFERENCE), chunk_size=4096) as writer:
        ids = {t.name: writer.add_topic(t.name, t.msgtype) for t in bag_topics(REFERENCE)}
        for topic, t_ns, raw in iter_raw(REFERENCE, set(ids)):
            writer.write(ids[topic], t_ns, raw)
    assert bag_info(bag)["message_count"] == MESSAGES
    (mcap,) = bag.glob("*.mcap")
    chunks = record_offsets(mcap)[OP_CHUNK]
    assert len(chunks) >= 4
    offset, length = chunks[len(chunks) // 2]
    cut(bag, offset + length - 1)
    status, out, err = reindex_cli(bag, capsys)
    assert status == 0, err
    recovered = int(out.split("recovered ")[1].split(" messages")[0])
    assert 0 < recovered < MESSAGES
    assert f"(the one it had listed {MESSAGES})" in out
    assert bag_info(bag)["message_count"] == recovered == independent_count(mcap)
    assert stamps(bag) == sorted(stamps(REFERENCE))[:recovered]


def test_a_complete_bag_is_refused_by_what_its_file_holds(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """An intact copy: "complete" with the file's evidence, one line, exit 2, nothing touched."""
    bag = reference_copy(tmp_path)
    (mcap,) = bag.glob("*.mcap")
    before = mcap.read_bytes()
    status, out, err = reindex_cli(bag, capsys)
    assert status == 2 and out == ""
    (line,) = err.strip().splitlines()
    assert line.endswith(f"is complete ({mcap.name} ends with its summary and footer and holds "
                         f"the {MESSAGES} messages metadata.yaml lists); nothing to reindex")
    assert mcap.read_bytes() == before


def test_a_complete_file_whose_metadata_yaml_disagrees_gets_it_rewritten(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """An intact file beside a metadata.yaml listing other counts is not complete: reindex
    writes the file's own counts."""
    bag = reference_copy(tmp_path)
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())
    meta["rosbag2_bagfile_information"]["message_count"] = MESSAGES + 100
    (bag / "metadata.yaml").write_text(yaml.safe_dump(meta))
    status, out, err = reindex_cli(bag, capsys)
    assert status == 0, err
    assert f"recovered {MESSAGES} messages" in out
    assert bag_info(bag)["message_count"] == MESSAGES


def test_a_sqlite3_bag_is_complete_only_when_it_holds_the_listed_rows(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """sqlite3: the listed count held is complete (refused); rows beyond the listed count
    (a metadata.yaml from before the last commit) are written into metadata.yaml."""
    from pkm_ros.bags import open_bag
    from pkm_ros.bags.contents import bag_topics, iter_raw
    from pkm_ros.bags.reader import custom_data

    bag = tmp_path / "db"
    with open_bag(bag, "sqlite3", "none", custom_data(REFERENCE)) as writer:
        ids = {t.name: writer.add_topic(t.name, t.msgtype) for t in bag_topics(REFERENCE)}
        for topic, t_ns, raw in iter_raw(REFERENCE, set(ids)):
            writer.write(ids[topic], t_ns, raw)
    status, _, err = reindex_cli(bag, capsys)
    assert status == 2 and "holds the 662 messages metadata.yaml lists" in err
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())
    meta["rosbag2_bagfile_information"]["message_count"] = 10
    (bag / "metadata.yaml").write_text(yaml.safe_dump(meta))
    status, out, err = reindex_cli(bag, capsys)
    assert status == 0, err
    assert f"recovered {MESSAGES} messages" in out
    assert bag_info(bag)["message_count"] == MESSAGES


def test_a_file_cut_before_its_magic_is_a_one_line_refusal(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Four bytes left: one line naming the file, exit 2."""
    bag = reference_copy(tmp_path)
    cut(bag, 4)
    status, _, err = reindex_cli(bag, capsys)
    assert status == 2
    (line,) = err.strip().splitlines()
    assert "is not an MCAP file" in line
