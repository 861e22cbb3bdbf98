"""`infomotiv run`'s summary: what R_ex means, and whether the run ran or was loaded."""

from click.testing import CliRunner

from infomotiv.cli import main


def test_run_summary_states_scale_threshold_and_a_loaded_record(tmp_path):
    args = ["run", "cartpole-swingup", "--batches", "12", "--out", str(tmp_path), "--quiet"]
    first = CliRunner().invoke(main, args)
    assert first.exit_code == 0, first.output
    head, line = first.stdout.splitlines()
    assert "12 batches, ran in" in head and "loaded" not in head
    assert "task scale (reward_scale) 4000" in line and "threshold 1000 not reached" in line
    again = CliRunner().invoke(main, args)
    assert again.exit_code == 0, again.output
    assert "loaded from an earlier record (not rerun" in again.stdout
    assert again.stdout.splitlines()[1] == line  # the same record


def test_reproduce_runs_its_sweep_and_prints_the_table_and_figure(tmp_path):
    out = tmp_path / "rep"
    args = ["reproduce", "--seeds", "2", "--batches", "15", "--out", str(out), "--jobs", "1",
            "--quiet"]  # fmt: skip
    res = CliRunner().invoke(main, args)
    assert res.exit_code == 0, res.output
    lines = res.stdout.splitlines()
    assert "reached 1000" in lines[0] and "p vs gamma=0" in lines[0]
    cells = [ln.split() for ln in lines[1:5]]
    assert sorted((c[0], c[1]) for c in cells) == [
        ("entropy", "0"), ("entropy", "1.25"), ("pi", "0"), ("pi", "1.25")
    ]  # fmt: skip
    assert all(c[3] == "2" for c in cells)  # runs per cell
    figure = out / "curves.png"
    assert lines[-1].endswith(f"figure: {figure}") and figure.read_bytes()[:4] == b"\x89PNG"
    assert "reproduce" in CliRunner().invoke(main, ["--help"]).stdout
    assert "cartpole-B" in CliRunner().invoke(main, ["reproduce", "--list"]).stdout
    bad = CliRunner().invoke(main, ["reproduce", "nope", "--out", str(out)])
    assert bad.exit_code != 0 and "unknown reproduction 'nope'" in bad.stderr
    bad = CliRunner().invoke(main, ["reproduce", "--seeds", "0", "--out", str(out)])
    assert bad.exit_code != 0 and "--seeds" in bad.stderr
