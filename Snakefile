# Foundation workflow (issue 2): load, validate and normalise each STEP file shipped with gmsh.
import glob, os, sys

STEPS = {}
for p in sorted(glob.glob(os.path.join(sys.prefix, "share", "doc", "gmsh", "**", "*.st*p"), recursive=True)):
    STEPS.setdefault(os.path.splitext(os.path.basename(p))[0].replace(".", "_"), p)


rule all:
    input: expand("results/meshes/{model}.ply", model=sorted(STEPS))


rule mesh:
    output: "results/meshes/{model}.ply"
    params: src=lambda w: STEPS[w.model]
    run:
        from swfg.mesh import load_mesh, normalize
        from swfg.io import write_mesh
        V, F, report = load_mesh(params.src, 50_000)
        write_mesh(output[0], normalize(V)[0], F)
