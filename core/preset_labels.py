"""Human names for the preset libraries' menus and charts, from each preset's own metadata.

A preset keeps its file name as its identifier (what a .blend stores and scripts pass); menus and
chart titles show a label made from its description: the first clause (up to a colon), without
its parenthetical details, and for a luminaire its photon efficacy ("Red/blue LED toplight,
3.0 µmol/J"); a leaf with a species shows it ("Tomato (Solanum lycopersicum L.)").
"""

from __future__ import annotations

import re


def first_clause(description: str) -> str:
    """The description up to its first colon, parenthetical details dropped, spaces tidied."""
    text = re.sub(r"\s*\([^()]*\)", "", description.split(":")[0])
    return " ".join(text.split()).rstrip(",.;")


def lamp_label(doc: dict) -> str:
    """Label of a lamp preset from its ``preset.json`` contents."""
    label = first_clause(str(doc.get("description", ""))) or str(doc.get("name", ""))
    efficacy = doc.get("efficacy_umol_j")
    if doc.get("kind") == "luminaire" and isinstance(efficacy, (int, float)) and efficacy > 0:
        label += f", {efficacy:.1f} µmol/J"
    return label


def leaf_label(doc: dict) -> str:
    """Label of a leaf preset from its JSON contents."""
    name, species = str(doc.get("name", "")), doc.get("species")
    if species:
        return f"{name.replace('_', ' ').capitalize()} ({species})"
    return first_clause(str(doc.get("description", ""))) or name
