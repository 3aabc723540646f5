"""README's "In Blender" section names every panel the way Blender's UI labels it.

Each bullet there opens with a panel's place and label in bold ("**Properties → Material →
GreenFlux Optics**"); a sub-panel is named in its parent's bullet as "**Distribution** sub-panel".
Both are checked against the panels' ``bl_*`` attributes, with Blender's own names for the editor,
the region and the Properties tab, so the README and the UI cannot drift apart.
"""

import re
from pathlib import Path

import bpy  # in requirements.txt: a missing bpy is a broken set-up, not a reason to skip

from greenflux import panels

README = Path(__file__).resolve().parents[2] / "README.md"
LEADING_BOLD = re.compile(r"\*\*(.+?)\*\*")
SUB_PANEL = re.compile(r"\*\*([^*]+)\*\* sub-panel")


def in_blender_bullets():
    """The bullets of README's "## In Blender" section, each joined into one line."""
    text = README.read_text(encoding="utf-8")
    section = text.split("\n## In Blender\n", 1)[1].split("\n## ", 1)[0]
    bullets, in_bullet = [], False
    for line in section.splitlines():
        if line.startswith("- "):
            bullets.append(line[2:].strip())
            in_bullet = True
        elif in_bullet and line.startswith("  "):
            bullets[-1] += " " + line.strip()
        else:
            in_bullet = False
    return bullets


def enum_item(rna_type, prop, identifier):
    return rna_type.bl_rna.properties[prop].enum_items[identifier]


def ui_path(panel):
    """Where the UI shows a panel, as the README writes it: editor, region or tab, label."""
    space = enum_item(bpy.types.Space, "type", panel.bl_space_type).name
    if panel.bl_region_type == "UI":
        region = enum_item(bpy.types.Region, "type", "UI").name
        return f"{space} → {region} (N) → {panel.bl_category} tab → {panel.bl_label}"
    assert (panel.bl_space_type, panel.bl_region_type) == ("PROPERTIES", "WINDOW"), panel
    # the tab's tooltip ("Object Data Properties") less its last word
    tab = enum_item(bpy.types.SpaceProperties, "context", panel.bl_context.upper()).description
    return f"{space} → {tab.removesuffix(' Properties')} → {panel.bl_label}"


def top_level(classes):
    return [c for c in classes if not getattr(c, "bl_parent_id", "")]


def named_panels():
    """{ui_path: (panel, its README bullet)} for the bullets that open with a panel."""
    found = {}
    for bullet in in_blender_bullets():
        match = LEADING_BOLD.match(bullet)
        assert match, f"README's In Blender bullet names no panel: {bullet[:60]}"
        found[match.group(1)] = bullet
    return found


def test_every_bullet_names_a_real_panel_as_the_ui_labels_it():
    real = {ui_path(p) for p in top_level(panels.classes)}
    for path in named_panels():
        assert path in real, f"README names {path!r}; the UI has {sorted(real)}"


def test_every_panel_has_its_bullet():
    named = named_panels()
    for panel in top_level(panels.classes):
        assert ui_path(panel) in named, f"README's In Blender section lacks {ui_path(panel)!r}"


def test_sub_panels_are_named_in_their_parents_bullet():
    named = named_panels()
    parents = top_level(panels.classes)
    sub_panels = [p for p in panels.classes if p not in parents]
    assert {p.bl_parent_id for p in sub_panels} <= {p.bl_idname for p in parents}, "a sub-sub-panel"
    for parent in parents:
        children = {p.bl_label for p in sub_panels if p.bl_parent_id == parent.bl_idname}
        named_children = set(SUB_PANEL.findall(named.get(ui_path(parent), "")))
        assert named_children == children, f"{ui_path(parent)}: README {named_children}, UI {children}"
