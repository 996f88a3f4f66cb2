"""The vocabularies (map sizes, precisions, filterings, pass orders, strategies) are defined once, in
oim.defaults (orders: PassOrder), and everything else derives from them: the modules that give the
names their meaning are keyed by them, the CLI offers exactly them, and no other module spells one out."""

import argparse
import ast
from pathlib import Path

import pytest

from oim import defaults
from oim.cli_parser import build_parser
from oim.core.lighting.passes import PASS_ORDERS, PassOrder
from oim.core.lighting.precision import PRECISIONS
from oim.core.lighting.strategies import STRATEGIES

APP = Path(__file__).resolve().parents[1] / "app" / "oim"
VOCABULARIES = {"precisions": defaults.PRECISION_NAMES, "filterings": defaults.FILTERINGS, "orders": PASS_ORDERS,
                "strategies": defaults.STRATEGY_NAMES}


def test_the_meanings_are_keyed_by_the_names():
    from oim.gl.bake import Filtering

    assert tuple(PRECISIONS) == defaults.PRECISION_NAMES and all(model.name == name for name, model in PRECISIONS.items())
    assert Filtering.ALL == defaults.FILTERINGS
    assert tuple(STRATEGIES) == defaults.STRATEGY_NAMES
    assert PASS_ORDERS == tuple(order.value for order in PassOrder)
    assert defaults.MAP_SIZES == (64, 128, 256, 512, 1024, 2048, 4096)


def _choices(parser: argparse.ArgumentParser, command: str, flag: str):
    sub = next(action for action in parser._actions if isinstance(action, argparse._SubParsersAction)).choices[command]
    return tuple(next(action for action in sub._actions if flag in action.option_strings).choices)


@pytest.mark.parametrize("command", ["shot", "view"])
def test_the_cli_offers_exactly_the_vocabularies(command):
    parser = build_parser()
    assert _choices(parser, command, "--precision") == defaults.PRECISION_NAMES
    assert _choices(parser, command, "--filtering") == defaults.FILTERINGS
    assert _choices(parser, command, "--strategy") == defaults.STRATEGY_NAMES
    if command == "shot":
        assert _choices(parser, command, "--order") == PASS_ORDERS
    for size in defaults.MAP_SIZES:
        assert parser.parse_args([command, "--map-size", str(size)]).map_size == size


def test_the_tour_checks_against_the_same_names():
    from oim.tour import steps

    assert steps.ORDERS == PASS_ORDERS
    assert (steps.PRECISION_NAMES, steps.FILTERINGS, steps.MAP_SIZES) == (defaults.PRECISION_NAMES, defaults.FILTERINGS, defaults.MAP_SIZES)


def spelled_out(source: str, filename: str = "<source>") -> list[str]:
    """Tuple, list or set displays of string constants that are one of the vocabularies (two names or more)."""
    found = []
    for node in ast.walk(ast.parse(source, filename)):
        if isinstance(node, (ast.Tuple, ast.List, ast.Set)) and len(node.elts) >= 2 \
                and all(isinstance(e, ast.Constant) and isinstance(e.value, str) for e in node.elts):
            names = {e.value for e in node.elts}
            found += [f"{filename}:{node.lineno}: the {what}" for what, vocabulary in VOCABULARIES.items() if names == set(vocabulary)]
    return found


def test_the_scan_finds_a_vocabulary_spelled_out():
    assert spelled_out('choices = ["8bit", "16f", "32f"]') != []
    assert spelled_out('x = ("additive-first", "subtractive-first")') != []
    assert spelled_out('x = ("8bit", "16f")') == []  # a selection is not the vocabulary


def test_no_module_but_defaults_spells_a_vocabulary_out():
    found = [hit for path in sorted(APP.rglob("*.py")) if path.name != "defaults.py"
             for hit in spelled_out(path.read_text(), str(path.relative_to(APP)))]
    assert found == []
