"""What the bench scripts share: where the corpus is, its entries in the
order tables list them, and the writer of generated tables.

A table goes between a pair of markers in a Markdown file:

    <!-- NAME:begin (PRODUCER) -->
    ...table...
    <!-- NAME:end -->

so that every table in a results file names the script that wrote it and
is replaced whole on the next run (never edited by hand)."""
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORPUS = os.path.join(os.path.dirname(ROOT), "shared", "corpus")
ENTRIES = ["chickenCrossing", "horse-gallop", "pcow", "flag", "walker", "CesiumMan", "Fox",
           "AnimatedMorphSphere", "MorphStressTest", "RiggedSimple", "AnimatedMorphCube"]


def survey_inputs(gen, work, families, frames, resolution):
    """(name, path) of every corpus entry (when ../shared/corpus is there) and
    of each generated family, written into `work` by the mpca-gen at `gen`;
    the creature keeps its own body size (`--resolution` is not its)."""
    import subprocess
    import sys
    inputs = []
    if os.path.isdir(CORPUS):
        inputs += [(e, os.path.join(CORPUS, e, e + ".pc2")) for e in ENTRIES]
    else:
        print("../shared/corpus is absent: generated families only", file=sys.stderr)
    for f in families:
        path = os.path.join(work, f + ".pc2")
        cmd = [gen, "--kind", f, "--frames", str(frames), "-o", path, "-f"]
        if f != "creature":
            cmd += ["--resolution", str(resolution)]
        subprocess.run(cmd, check=True)
        inputs.append(("gen:" + f, path))
    return inputs


def replace_section(path, name, table, producer):
    text = open(path, encoding="utf-8").read()
    begin, end = f"<!-- {name}:begin ({producer}) -->\n", f"<!-- {name}:end -->\n"
    if begin not in text or end not in text:
        raise SystemExit(f"{path} has no {name} markers (expected {begin.strip()} ... {end.strip()})")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    with open(path, "w", encoding="utf-8") as f:
        f.write(head + begin + table.rstrip("\n") + "\n" + end + tail)


if __name__ == "__main__":
    # bench/decoder_size.sh build | python3 bench/bench_common.py bench/results.md decoder-size "bench/decoder_size.sh"
    import sys
    if len(sys.argv) != 4:
        raise SystemExit("usage: bench_common.py FILE.md NAME PRODUCER < table")
    replace_section(sys.argv[1], sys.argv[2], sys.stdin.read(), sys.argv[3])
