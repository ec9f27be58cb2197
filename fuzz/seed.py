#!/usr/bin/env python3
"""Seed corpora for the fuzz targets from data/records: the first 4 KiB of each sample (the
header and a few data lines, where every count and layout is read), CR-only, BOM and
decimal-comma variants, and small zip/tar/tar.gz/gz archives of them for `archive`.
Run from fuzz/: python3 seed.py (writes corpus/<target>/, ignored by git)."""
import gzip, io, os, pathlib, tarfile, zipfile

root = pathlib.Path(__file__).resolve().parent
data = root.parent / "data" / "records"
by_target = {
    "peer_at2": ["peer_at2"], "cosmos_v2": ["cosmos_v2c"], "csmip_v2": ["csmip_v2"],
    "smc": ["smc"], "knet": ["knet"], "text2": ["csv"], "text1": ["csv"],
}
heads = {}
for f in sorted(data.rglob("*")):
    if f.is_file() and f.suffix != ".md":
        heads[f] = f.read_bytes()[:4096]

def put(target, name, content):
    d = root / "corpus" / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(content)

for f, head in heads.items():
    variants = {
        "": head,
        ".cr": head.replace(b"\r\n", b"\n").replace(b"\n", b"\r"),
        ".bom": b"\xef\xbb\xbf" + head,
    }
    if f.parent.name == "csv":
        variants[".comma"] = b"\n".join(
            l.replace(b".", b",").replace(b",", b";", 1) if l[:1].isdigit() else l
            for l in head.split(b"\n"))
        variants[".one"] = b"\n".join(l.split(b",")[-1] for l in head.split(b"\n"))
    for suffix, content in variants.items():
        put("sniff", f.name + suffix, content)
        for target, dirs in by_target.items():
            if f.parent.name in dirs:
                put(target, f.name + suffix, content)

# archive target: the first byte picks zip (0), tar (1), tar.gz (2), gz (3).
small = {f.name: h[:1500] for f, h in list(heads.items())[::5]}
zbuf = io.BytesIO()
with zipfile.ZipFile(zbuf, "w", zipfile.ZIP_DEFLATED) as z:
    z.writestr("d/", b"")
    for n, h in small.items():
        z.writestr("d/" + n, h)
    z.writestr("__MACOSX/d/._x", b"\x00\x05")
tbuf = io.BytesIO()
with tarfile.open(fileobj=tbuf, mode="w", format=tarfile.GNU_FORMAT) as t:
    for n, h in small.items():
        info = tarfile.TarInfo("d/" + n)
        info.size = len(h)
        t.addfile(info, io.BytesIO(h))
put("archive", "zip", b"\x00" + zbuf.getvalue())
put("archive", "tar", b"\x01" + tbuf.getvalue())
put("archive", "tgz", b"\x02" + gzip.compress(tbuf.getvalue()))
put("archive", "gz", b"\x03" + gzip.compress(next(iter(small.values()))))
# The parsers and the CSV readers of quakespec's own files.
for n, t in {
    "nga": "nga-west2", "log": "log:0.01:10:100", "list": "0.01, 0.1,1,10",
    "file": "@# periods\r\n0.1\n\n0.2 # s\r1\n", "bom": "@\ufeff0.1\n1",
}.items():
    put("periods", n, t.encode())
for n, t in {"one": "0.05", "list": "0, 0.02,0.05,0.1", "neg": "-0.05"}.items():
    put("dampings", n, t.encode())
head = "record,damping,period_s,sd_m,sv_mps,sa_g,psv_mps,psa_g\n"
rows = "".join(f"{r},0.05,{t},{t*t/40:.6e},{t/6:.6e},{1/t:.6e},{t/6.3:.6e},{1/t:.6e}\n"
               for r in ["a", '"b,c"', "d"] for t in [0.1, 0.2, 1.0])
put("spectra_csv", "m", (head + rows).encode())
put("spectra_csv", "in", ("\ufeff" + head.replace("_m,", "_in,").replace("mps", "inps")
                          + rows).replace("\n", "\r\n").encode())
put("target_csv", "t", b"period_s,psa_g\n0.01,0.4\n0.2,1.0\n1,0.5\n10,0.02\n")
put("target_csv", "bom", b"\xef\xbb\xbfperiod_s, psa_g\r\n\r\n0.1, 1\r\n1,0.5\r\n")
print("seeded", root / "corpus")
