"""CLI through main(argv): exit codes, one-line errors, files written."""

from __future__ import annotations

import pytest

from stewart_pin.cli import main


def test_info_prints_the_default_robot(capsys):
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    assert "robot fum" in out
    assert "leg9" in out and "pneumatic" in out
    assert "total 3909.0 kg" in out


def test_urdf_writes_three_files(tmp_path, capsys):
    assert main(["urdf", "--out", str(tmp_path / "r.urdf")]) == 0
    for name in ("r.urdf", "r.closures.yaml", "r.xml"):
        assert (tmp_path / name).stat().st_size > 500
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp files left


@pytest.mark.parametrize("argv, text", [
    (["info", "--config", "/nonexistent.toml"], "config: file not found"),
    (["nope"], "invalid choice"),
    (["urdf"], "the following arguments are required: --out"),
])
def test_bad_input_exits_2_with_one_line(argv, text, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert text in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_bad_config_value_is_named(tmp_path, capsys):
    from stewart_pin.params import default_config_path

    bad = default_config_path().read_text().replace("stroke = 0.90", "stroke = -0.90")
    path = tmp_path / "bad.toml"
    path.write_text(bad)
    assert main(["info", "--config", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "stewart-pin info: error: geometry.stroke: must be > 0, got -0.9"
