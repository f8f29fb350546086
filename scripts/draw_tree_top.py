"""Draw the top levels of a mission tree, readable at a page's width: the README's tree picture.

Reads a tree as the runner writes it (`objsearch tree SCENARIO --out DIR` -> DIR/mission.dot), keeps the nodes
within DEPTH of the root, notes on each cut node how many lie below it, and has graphviz's `dot` draw the PNG.

    .venv/bin/objsearch tree sandwich_mission --out runs/trees
    .venv/bin/python scripts/draw_tree_top.py runs/trees/mission.dot --out docs/figures/sandwich_mission_tree_top.png
"""
from __future__ import annotations

import argparse
import subprocess
from collections import deque
from pathlib import Path

import pydot

MEMORY_MARK = "\u24c2 "


def _unquoted(name: str) -> str:
    return name[1:-1] if len(name) >= 2 and name[0] == name[-1] == '"' else name


def top_of_tree(graph: pydot.Dot, depth: int) -> pydot.Dot:
    """The nodes within `depth` edges of the root, each cut one labelled with the count of nodes below it."""
    children: dict[str, list[str]] = {}
    for edge in graph.get_edges():
        children.setdefault(edge.get_source(), []).append(edge.get_destination())
    targets = {child for kids in children.values() for child in kids}
    nodes = {node.get_name(): node for node in graph.get_nodes() if node.get_name() not in ("node", "graph", "edge")}
    (root,) = [name for name in nodes if name not in targets]
    level = {root: 0}
    queue = deque([root])
    while queue:
        name = queue.popleft()
        for child in children.get(name, []):
            if child not in level:
                level[child] = level[name] + 1
                queue.append(child)

    def below(name: str) -> int:
        return sum(1 + below(child) for child in children.get(name, []))

    top = pydot.Dot(graph_type="digraph", ordering="out", rankdir="LR", nodesep="0.08", ranksep="0.25")
    top.set_node_defaults(fontname="DejaVu Sans", fontsize="11")
    for name, node in nodes.items():
        if level.get(name, depth + 1) > depth:
            continue
        attributes = dict(node.get_attributes())
        attributes["fontsize"] = "11"
        attributes["fontname"] = "DejaVu Sans"
        # py_trees marks composites with memory by a circled M, which no font here draws: the shape tells the kind
        label = _unquoted(attributes.get("label", name)).replace(MEMORY_MARK, "")
        hidden = below(name) if level[name] == depth else 0
        attributes["label"] = f'"{label}\\n({hidden} below)"' if hidden else f'"{label}"'
        top.add_node(pydot.Node(name, **attributes))
    for source, kids in children.items():
        for child in kids:
            if level.get(source, depth + 1) < depth and level.get(child, depth + 1) <= depth:
                top.add_edge(pydot.Edge(source, child))
    return top


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dot_file", type=Path)
    parser.add_argument("--depth", type=int, default=2)
    parser.add_argument("--dpi", type=int, default=80)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    (graph,) = pydot.graph_from_dot_file(str(args.dot_file))
    source = top_of_tree(graph, args.depth).to_string()
    subprocess.run(["dot", "-Tpng", f"-Gdpi={args.dpi}", "-o", str(args.out)], input=source.encode(), check=True)
    print(args.out)


if __name__ == "__main__":
    main()
