"""Specification of chapter 4's separated design: the graph of Figure 4.6 and the robust information flow filter (4.21)-(4.22)."""

import numpy as np
import pytest

from cfswarm.lpv.formation_design import (
    filter_design_plant,
    load_formation_design,
    synthesize_filter,
)
from cfswarm.lpv.state_space import first_order_filter, lower_feedback
from firmware_params import ConfigError

# gamma_F is reproduced to -0.12 % (1.4492 against 1.4509); the tolerance leaves room for solvers.
IFF_TOLERANCE = 0.005
OMEGA_PER_SAMPLE = np.linspace(1e-6, np.pi, 20001)


@pytest.fixture(scope="module")
def design():
    return load_formation_design()


@pytest.fixture(scope="module")
def synthesis(design):
    return synthesize_filter(design)


def loop_peak_gain(design, filter_) -> float:
    """Peak gain of the filter design loop of Figure 4.3 closed by filter_, over the whole Nyquist band."""
    plant = filter_design_plant(design)
    loop = lower_feedback(plant.as_state_space(), filter_, 1, 1)
    assert loop.is_stable()
    return loop.peak_gain(OMEGA_PER_SAMPLE / design.unicycle.sample_time_s)


def test_the_graph_has_the_eigenvalues_the_thesis_prints(design):
    modes = design.graph.modes()
    assert modes.lambda_2() == pytest.approx(design.thesis_lambda_2, abs=5e-5)
    assert modes.lambda_max() == pytest.approx(design.thesis_lambda_max, abs=1e-9)
    assert modes.eigenvalues[0] == pytest.approx(0.0, abs=1e-12)
    assert design.graph.leaders == (4,)  # agent 5, the row of zeros in (4.20)
    L = design.graph.laplacian()
    assert np.allclose(L.sum(axis=1), 0.0)
    assert np.allclose(modes.Z @ np.diag(modes.eigenvalues) @ np.linalg.inv(modes.Z), L)


def test_filter_gamma_is_within_half_a_percent_of_the_thesis(design, synthesis):
    assert synthesis.gamma == pytest.approx(design.iff_thesis_gamma, rel=IFF_TOLERANCE)


def test_the_synthesised_filter_meets_its_gamma_on_the_closed_loop(design, synthesis):
    assert loop_peak_gain(design, synthesis.filter) <= synthesis.gamma * (1 + 1e-3)


def test_the_thesis_filter_meets_the_thesis_gamma_in_the_same_loop(design, synthesis):
    # F of (4.22) in this loop scores 1.4498: below the thesis's gamma_F and above our optimum,
    # which is what a filter the thesis synthesised at gamma_F must do.
    thesis_filter = first_order_filter(design.iff_thesis_filter, 1, design.unicycle.sample_time_s)
    gain = loop_peak_gain(design, thesis_filter)
    assert synthesis.gamma * (1 - 1e-3) <= gain <= design.iff_thesis_gamma


def test_the_filter_is_the_thesis_filter_to_within_one_percent_away_from_the_regularised_integrator(design, synthesis):
    # above 0.05 rad per sample (5 rad/s), 500 times the regularised integrator pole 1 - 0.9999
    omega = OMEGA_PER_SAMPLE[OMEGA_PER_SAMPLE > 0.05] / design.unicycle.sample_time_s
    ours = synthesis.filter.frequency_response(omega)[:, 0, 0]
    thesis = first_order_filter(design.iff_thesis_filter, 1, design.unicycle.sample_time_s).frequency_response(omega)[:, 0, 0]
    assert np.max(np.abs(ours / thesis - 1.0)) < 0.01


@pytest.mark.parametrize("lam", [0.0821, 0.5, 1.0, 1.5, 2.0, 1.0 + 1.0j, 1.0 - 0.6j, 0.3 + 0.7j])
def test_the_virtual_network_is_stable_for_every_eigenvalue_in_the_perron_disc(synthesis, lam):
    # modal virtual loop p = F e, e = lam (r - z^-1 p): state [p(k-1), x_F]
    f = synthesis.filter
    n = f.n_states
    A = np.zeros((n + 1, n + 1), dtype=complex)
    A[0, 0] = -lam * f.D[0, 0]
    A[0, 1:] = f.C[0]
    A[1:, 0] = -lam * f.B[:, 0]
    A[1:, 1:] = f.A
    assert np.max(np.abs(np.linalg.eigvals(A))) < 1.0


@pytest.mark.parametrize(
    ("original", "replacement", "key"),
    [
        ("w_f: {b0: 0.8, b1: -0.7, a1: -1.0}", "w_f: {b0: 0.8, b1: -0.7, a1: -1.5}", "information_flow_filter.w_f.a1"),
        ("j: {b0: 0.0, b1: 0.6321, a1: -0.3679}", "j: {b0: 0.0, b1: 0.6321, a1: -1.0}", "coupled.j.a1"),
        ("- [2, 3]", "- [1, 3]", "graph.neighbours"),
        ("integrator_pole: 0.9999", "integrator_pole: 1.0", "integrator_pole"),
    ],
)
def test_bad_formation_files_are_refused_naming_the_file_and_key(tmp_path, original, replacement, key):
    from cfswarm.lpv.formation_design import DEFAULT_FORMATION_FILE

    text = DEFAULT_FORMATION_FILE.read_text()
    assert original in text
    bad = tmp_path / "formation.yaml"
    bad.write_text(text.replace(original, replacement, 1))
    with pytest.raises(ConfigError) as error:
        load_formation_design(bad)
    assert str(bad) in str(error.value) and key in str(error.value)


def test_cli_prints_gamma_beside_the_thesis_value(capsys):
    import argparse

    from cfswarm.lpv.cli import add_parser

    parser = argparse.ArgumentParser(prog="cfswarm")
    add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["lpv", "synthesize", "--example", "iff"])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert out.startswith("gamma = 1.4") and "(thesis 1.4509)" in out and "thesis (4.22)" in out


def test_cli_refuses_a_grid_for_the_filter(capsys):
    import argparse

    from cfswarm.lpv.cli import add_parser

    parser = argparse.ArgumentParser(prog="cfswarm")
    add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["lpv", "synthesize", "--example", "iff", "--grid", "3"])
    assert args.func(args) == 2
    assert "drop --grid" in capsys.readouterr().err


def test_the_filter_synthesis_is_deterministic(design, synthesis):
    again = synthesize_filter(design)
    assert again.gamma == synthesis.gamma
    for name in ("A", "B", "C", "D"):
        assert np.array_equal(getattr(again.filter, name), getattr(synthesis.filter, name))
