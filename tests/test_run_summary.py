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
