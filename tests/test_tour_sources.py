"""The tour's claims are sourced: every extension it names, every year it states, every attribution,
has an entry in oim.tour.sources linking the OpenGL registry's text or the paper; the page lists
them and each step links the ones it cites. And the page's course parts are there without scripts."""

from __future__ import annotations

import re

import pytest

from oim.commands.tour import RenderedStep, tour_page
from oim.tour.sources import SOURCES, cited_by, extensions_named
from oim.tour.steps import bundled_tour_path, load_tour

TOUR = load_tour()


def step_text(step) -> str:
    return " ".join((step.title, step.text, step.equation, step.try_page or step.try_this))


def test_every_extension_the_tour_names_has_its_registry_text():
    named = extensions_named(bundled_tour_path().read_text(encoding="utf-8"))
    assert {"EXT_blend_subtract", "ARB_multitexture", "EXT_texture_env_dot3", "NV_texture_env_combine4"} <= named  # the regex finds them
    keys = {source.key: source for source in SOURCES}
    for name in named:
        assert name.lower() in keys, f"{name} is named in the tour but has no source"
        vendor = name.split("_")[0]
        if name == "ARB_imaging":  # no text of its own in the registry: the OpenGL 1.2 specification defines it
            assert keys[name.lower()].url == "https://registry.khronos.org/OpenGL/specs/gl/glspec121.pdf"
        else:
            assert keys[name.lower()].url == f"https://registry.khronos.org/OpenGL/extensions/{vendor}/{name}.txt"


def test_every_source_is_a_link_and_is_cited():
    cited = {source.key for step in TOUR.steps for source in cited_by(step_text(step))}
    for source in SOURCES:
        assert re.fullmatch(r"https://[\w.-]+/\S*", source.url), source
        assert source.key in cited, f"{source.key} is cited by no step"
        if source.url.startswith("https://doi.org/"):
            assert re.fullmatch(r"https://doi\.org/10\.\d+/[\w.]+", source.url)
    assert len({source.key for source in SOURCES}) == len(SOURCES)


@pytest.mark.parametrize("number", range(1, len(TOUR.steps) + 1))
def test_every_year_a_step_states_is_in_a_source_it_cites(number):
    step = TOUR.steps[number - 1]
    text = step_text(step)
    cited = " ".join(source.text for source in cited_by(text))
    for year in set(re.findall(r"\b(19[5-9]\d|20[0-2]\d)\b", text)):
        assert year in cited, f"step {number} states {year} and cites nothing that says it ({[s.key for s in cited_by(text)]})"


def test_the_corrected_sentences_stay_corrected():
    """The reviewer's findings (issue 24): each false sentence is gone and its correction is there."""
    text = {number: step_text(step) for number, step in enumerate(TOUR.steps, start=1)}
    assert "core\nin OpenGL 1.2" not in text[10] and "OpenGL 1.4" in text[10] and "ARB_imaging" in text[10]
    assert "glColor3f(kx, kx, kx)" not in text[10] and "kx * Cl_r * Cd_r" in text[10]
    assert "not a floor" not in text[13] and "not a bound" in text[13] and "rounds down by\n0.22" not in text[13]
    assert "{diagonal_bias}" in text[13] and "{diagonal_colour_rounding}" in text[13]
    assert "glAccum(GL_ACCUM" in text[18] and "{light_draws}" in text[18]
    assert "multitexturing (ARB_multitexture)\napplies" not in text[19] and "NV_texture_env_combine4" in text[19]
    assert "emboss" in text[19]
    assert "1990s" not in text[20] and "signed 16-bit buffer" not in text[20] and "GL_RETURN" in text[20]
    assert "Texture combiners (ARB_multitexture, two units)" not in text[20]
    assert "Peercy, Airey and Cabral" in text[21] and "(Kilgard, 2000)" not in text[21]


VIEWER_ONLY = ("right mouse", "right drag", "press p", "the panel", "strategy menu", "map thumbnails", "in the light section",
               "oim passes section", "with the wheel", "[ and ]")


def test_the_pages_try_it_names_the_pages_controls():
    for number, step in enumerate(TOUR.steps, start=1):
        assert step.try_page, f"step {number} has no Try it for the page"
        lowered = step.try_page.lower()
        assert not [words for words in VIEWER_ONLY if words in lowered], (number, step.try_page)
        for control, words in (("order", "naive order"), ("intensity", "intensity"), ("presets", "+y"), ("ambient_first", "ambient first")):
            if words in lowered:
                assert control in step.controls, f"step {number}'s Try it names '{words}' but the page gives it no such control"


def test_without_scripts_the_page_has_its_questions_hints_and_sources():
    rendered = [RenderedStep(step, f"images/step-{n:02d}.png", step.equation, [], 0.0) for n, step in enumerate(TOUR.steps, start=1)]
    page = tour_page(TOUR, rendered)  # no scripts: the static page
    quizzes = [number for number, step in enumerate(TOUR.steps, start=1) if step.quiz]
    assert len(quizzes) >= 5
    for number in quizzes:
        section = re.search(rf'<section id="step-{number}">(.*?)</section>', page, re.S).group(1)
        assert '<p class="quiz-question"><b>Question:</b>' in section and "<summary>Hint</summary>" in section
    assert "course-controls" not in page  # controls only where the live canvas can drive them
    anchors = set(re.findall(r'<li id="source-([\w.-]+)">', page))
    assert anchors == {source.key for source in SOURCES}
    assert set(re.findall(r'href="#source-([\w.-]+)"', page)) <= anchors
    assert page.count('<p class="sources">Sources:') >= 8
