"""Specification of `cfswarm lpv synthesize` and `cfswarm certify` as registered by cfswarm.lpv.cli and cfswarm.certify_cli."""

import argparse

import pytest

from cfswarm.certify_cli import add_certify_parser
from cfswarm.lpv.cli import add_parser


def run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="cfswarm")
    commands = parser.add_subparsers(dest="command", required=True)
    add_parser(commands)
    add_certify_parser(commands)
    args = parser.parse_args(argv)
    return args.func(args)


def test_synthesize_prints_gamma_beside_the_thesis_value_and_the_solver_status(capsys):
    assert run(["lpv", "synthesize", "--example", "unicycle-ct", "--grid", "2"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("gamma = ")
    assert "(thesis 0.8455)" in out and "CLARABEL: optimal" in out


def test_synthesize_refuses_an_unknown_example():
    with pytest.raises(SystemExit):
        run(["lpv", "synthesize", "--example", "submarine"])


def test_certify_with_a_given_gamma_reports_the_verdict_and_exits_zero_when_it_holds(capsys):
    assert run(["certify", "--mission", "source-seeking", "--gamma", "0.01"]) == 0
    out = capsys.readouterr().out
    assert "the condition HOLDS" in out and "smallest damping" in out


def test_certify_exits_one_when_the_damping_is_too_small(capsys):
    assert run(["certify", "--mission", "source-seeking", "--gamma", "0.5"]) == 1
    assert "does NOT hold" in capsys.readouterr().out


def test_certify_names_a_missing_mission_and_exits_two(capsys):
    assert run(["certify", "--mission", "no-such-mission", "--gamma", "0.1"]) == 2
    assert "no-such-mission" in capsys.readouterr().err


def test_write_cache_refuses_a_custom_grid(capsys):
    assert run(["lpv", "synthesize", "--example", "unicycle-ct", "--grid", "2", "--write-cache"]) == 2
    assert "drop --grid" in capsys.readouterr().err
