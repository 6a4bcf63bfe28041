"""Writes the example portfolio's synthetic trusses: the reconstructed Pontelagoscuro frame
(crates/vbi-frame/data/pontelagoscuro.reconstructed.frame) stretched along the span to other
lengths — the same 12 node intervals, sections, joints, bearings and check members, every x
scaled. They are examples of other spans for the network assessment, not models of real bridges:
a shorter span with the Pontelagoscuro sections is stiffer and less stressed than a real one
would be designed. Run: python3 examples/portfolio/make_spans.py"""
import pathlib

HERE = pathlib.Path(__file__).resolve().parent
SRC = HERE.parents[1] / "crates/vbi-frame/data/pontelagoscuro.reconstructed.frame"

for length in (44.55, 74.25):
    f = length / 59.40
    out = [f"# synthetic: the reconstructed Pontelagoscuro frame stretched to {length:.2f} m (every x × {f:.4f}); "
           "written by examples/portfolio/make_spans.py, an example span, not a real bridge"]
    for line in SRC.read_text().splitlines():
        if line.startswith("node,"):
            _, name, x, y, z = line.split(",")
            line = f"node,{name},{float(x) * f:.6g},{y},{z}"
        elif line.startswith("name,"):
            line = f"name,Synthetic truss ({length:.2f} m, stretched Pontelagoscuro), 3D frame"
        out.append(line)
    (HERE / f"truss-{length:.0f}m.frame").write_text("\n".join(out) + "\n")
