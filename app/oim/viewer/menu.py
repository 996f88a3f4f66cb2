"""The viewer's menu bar: File, View, Strategy, Tour, Help, the probe's toggle, the tour's counter and the status."""

from __future__ import annotations

from imgui_bundle import imgui

from oim.viewer.parts import largest_text_scale

TEXT_SIZES = (1.0, 1.25, 1.5, 2.0, 2.5, 3.0)  # View > Text size, those the window fits (Ctrl + = steps by 0.25)


def draw_menu(viewer) -> None:
    state = viewer.state
    if not imgui.begin_main_menu_bar():
        return
    if imgui.begin_menu("File"):
        if imgui.menu_item("Open...", "O", False)[0]:
            viewer.open_file_dialog()
        if imgui.begin_menu("Recent", bool(viewer.jobs.recent)):
            for path in viewer.jobs.recent:
                if imgui.menu_item(path, "", False)[0]:
                    viewer.open_model(path)
            imgui.end_menu()
        if imgui.menu_item("Bundled bunny", "", False)[0]:
            viewer.open_model(None)
        if imgui.menu_item("Screenshot", "F12", False)[0]:
            viewer.save_screenshot()
        _, viewer.ui.include_ui_in_screenshots = imgui.menu_item("Screenshots include the UI", "", viewer.ui.include_ui_in_screenshots)
        if imgui.menu_item("Quit", "Ctrl+Q", False)[0]:
            viewer.window.close()
        imgui.end_menu()
    if imgui.begin_menu("View"):
        for count in (1, 2, 3, 4):
            if imgui.menu_item(f"{count} pane{'s' if count > 1 else ''}", "", state.pane_count == count)[0]:
                state.pane_count = count
                state.changed()
        toggled_panel, state.show_panel = imgui.menu_item("Panel", "", state.show_panel)
        toggled_strip, state.show_pass_strip = imgui.menu_item("Pass strip", "", state.show_pass_strip)
        changed, state.wipe = imgui.menu_item("Wipe in pane 1", "D", state.wipe)
        toggled_wireframe, state.wireframe = imgui.menu_item("Wireframe", "W", state.wireframe)
        toggled_two_sided, state.two_sided = imgui.menu_item("Back faces lit (two-sided)", "B", state.two_sided)
        changed |= toggled_wireframe or toggled_two_sided
        changed |= toggled_panel or toggled_strip
        if imgui.menu_item("Reset view", "R", False)[0]:
            state.reset_view()
        if imgui.begin_menu("Text size (projector)"):
            for scale in (s for s in TEXT_SIZES if s <= largest_text_scale(viewer.window.size)):
                if imgui.menu_item(f"{scale * 100:.0f} %", "Ctrl 0" if scale == 1.0 else "", viewer.text_scale == scale)[0]:
                    viewer.set_text_scale(scale)
            imgui.end_menu()
        if imgui.menu_item("Full screen", "F11", viewer.window.fullscreen)[0]:
            viewer.window.fullscreen = not viewer.window.fullscreen
        if changed:
            state.changed()
        imgui.end_menu()
    if imgui.begin_menu("Strategy"):
        from oim.defaults import STRATEGY_NAMES

        for name in STRATEGY_NAMES:
            if imgui.menu_item(name, "", state.strategy == name)[0] and state.strategy != name:
                state.strategy = name
                state.changed()
        imgui.end_menu()
    if imgui.begin_menu("Tour"):
        player = viewer.tour.player
        if imgui.menu_item("Start the bundled tour" if player is None else "Leave the tour", "T", False)[0]:
            viewer.tour.stop() if player is not None else viewer.tour.start()
        if imgui.menu_item("Open a tour file...", "", False)[0]:
            viewer.open_file_dialog(tour=True)
        if player is not None:
            imgui.separator()
            for index, step in enumerate(player.tour.steps):
                if imgui.menu_item(f"{index + 1}. {step.title}", "", index == player.index)[0]:
                    viewer.tour.go_to(index)
        imgui.end_menu()
    if imgui.begin_menu("Help"):
        if imgui.menu_item("Keys and mouse", "H", viewer.ui.show_help)[0]:
            viewer.ui.show_help = not viewer.ui.show_help
        imgui.end_menu()
    toggled, state.probing = imgui.menu_item("Probe (P)", "", state.probing)  # a toolbar toggle in the menu bar
    if toggled:
        state.changed()
    if viewer.tour.player is not None:
        imgui.text_colored((1.0, 0.84, 0.25, 1.0), _fitted(f"   tour: {viewer.tour.player.counter}"))
    if viewer.messages.status:
        shown = _fitted(f"   {viewer.messages.status}")
        imgui.text_disabled(shown)
        if shown != f"   {viewer.messages.status}" and imgui.is_item_hovered():
            imgui.set_tooltip(viewer.messages.status)
    imgui.end_main_menu_bar()


def _fitted(text: str) -> str:
    """`text` as much of it as the menu bar has room for, words cut off ending in "...", or "" (at a
    large text size the menus take the bar); the whole text is the item's tooltip."""
    room = imgui.get_content_region_avail()[0] - imgui.get_style().item_spacing[0]
    if imgui.calc_text_size(text)[0] <= room:
        return text
    words = text.split(" ")
    while words and imgui.calc_text_size(" ".join(words) + " ...")[0] > room:
        words.pop()
    return " ".join(words) + " ..." if any(words) else ""
