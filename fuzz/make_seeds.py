#!/usr/bin/env python3
"""Writes the hand-made URDF seeds in fuzz/seeds/urdf/: documents at and just over each input
limit of the importer (nesting, attributes, nodes, a DTD with entities) and a chain of joints at
and over the joint limit, so that the fuzzer starts next to every boundary. Run it from anywhere;
the files are committed, so it is only needed to change them."""
from pathlib import Path

OUT = Path(__file__).resolve().parent / "seeds" / "urdf"
INERTIAL = ('<inertial><origin xyz="0 0 0.05" rpy="1.5708 0 0"/><mass value="1"/>'
            '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>')


def chain(n, extra=""):
    out = ['<?xml version="1.0"?>', '<robot name="chain">', '  <link name="l0"/>']
    for i in range(1, n + 1):
        out.append(f'  <link name="l{i}">{INERTIAL}</link>')
        out.append(f'  <joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
                   f'<origin xyz="0 0 0.1" rpy="0 1.570796325 0"/><axis xyz="0 0 1"/>'
                   f'<limit lower="-1" upper="1" effort="10" velocity="1"/></joint>')
    out.append(extra)
    out.append("</robot>")
    return "\n".join(out) + "\n"


def nested(n):
    return "<a>" * n + "</a>" * n


def attributes(n):
    return "<extra " + " ".join(f'a{k}="{k} &gt; {k}"' for k in range(n)) + "/>"


LAUGHS = ['<?xml version="1.0"?>', '<!DOCTYPE robot [', '  <!ENTITY lol "lol">']
LAUGHS += [f'  <!ENTITY lol{k} "{("&lol" + (str(k - 1) if k > 1 else "") + ";") * 10}">' for k in range(1, 10)]
LAUGHS += [']>', '<robot name="&lol9;"><link name="l0"/></robot>', '']

SEEDS = {
    "chain-12.urdf": chain(12),
    "chain-13.urdf": chain(13),
    "depth-64.urdf": chain(1, nested(63)),
    "depth-65.urdf": chain(1, nested(64)),
    "attributes-64.urdf": chain(1, attributes(64)),
    "attributes-65.urdf": chain(1, attributes(65)),
    "wide.urdf": chain(1, "<!-- a > b -->" + "<e/>" * 2000 + "<![CDATA[<a><a>]]><?pi <a> ?>"),
    "billion-laughs.urdf": "\n".join(LAUGHS),
    "doctype.urdf": chain(1).replace("<robot", "<!DOCTYPE robot>\n<robot", 1),
}

OUT.mkdir(parents=True, exist_ok=True)
for name, text in SEEDS.items():
    (OUT / name).write_text(text)
