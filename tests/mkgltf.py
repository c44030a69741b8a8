"""mkgltf.py: small glTF files for the tests, made without libraries.

  mkgltf.py ext OUT.gltf BASE MR [FACTORS]   textures beside the file (relative URIs)
  mkgltf.py glb OUT.glb BASE MR [FACTORS]    the textures embedded in the binary chunk
  mkgltf.py datauri OUT.gltf BASE MR         the textures as base64 data URIs
  mkgltf.py specgloss OUT.gltf DIFFUSE SG    KHR_materials_pbrSpecularGlossiness
  mkgltf.py factors OUT.gltf R,G,B METAL ROUGH   factors and no textures
  mkgltf.py two OUT.gltf                     two materials, named "rock" and "gold"
  mkgltf.py missing OUT.gltf                 a base colour texture that is not there
  mkgltf.py remote OUT.gltf                  a base colour texture on a web server
FACTORS is R,G,B,METAL,ROUGH (glTF's baseColorFactor, metallicFactor and
roughnessFactor). BASE, MR, DIFFUSE and SG are PNG files.
"""
import base64
import json
import os
import struct
import sys


def material(base, mr, f=None):
    m = {"name": "painted", "pbrMetallicRoughness": {}}
    p = m["pbrMetallicRoughness"]
    if base is not None:
        p["baseColorTexture"] = {"index": base}
    if mr is not None:
        p["metallicRoughnessTexture"] = {"index": mr}
    if f:
        p["baseColorFactor"] = f[:3] + [1.0]
        p["metallicFactor"], p["roughnessFactor"] = f[3], f[4]
    return m


def doc(materials, images):
    return {"asset": {"version": "2.0", "generator": "appfab tests/mkgltf.py"}, "materials": materials,
            "textures": [{"source": i} for i in range(len(images))], "images": images}


def write(path, d):
    with open(path, "w") as f:
        json.dump(d, f, indent=1, sort_keys=True)


def glb(path, d, blobs):
    binary, views = b"", []
    for b in blobs:
        views.append({"buffer": 0, "byteOffset": len(binary), "byteLength": len(b)})
        binary += b + b"\0" * (-len(b) % 4)
    d["buffers"] = [{"byteLength": len(binary)}]
    d["bufferViews"] = views
    js = json.dumps(d, sort_keys=True).encode()
    js += b" " * (-len(js) % 4)
    out = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + 8 + len(binary))
    out += struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", len(binary), b"BIN\0") + binary
    with open(path, "wb") as f:
        f.write(out)


def main(a):
    mode, out = a[0], a[1]
    rel = lambda p: os.path.relpath(p, os.path.dirname(os.path.abspath(out)))
    factors = [float(x) for x in a[4].split(",")] if len(a) > 4 else None
    if mode == "ext":
        write(out, doc([material(0, 1, factors)], [{"uri": rel(a[2])}, {"uri": rel(a[3])}]))
    elif mode == "glb":
        blobs = [open(p, "rb").read() for p in a[2:4]]
        glb(out, doc([material(0, 1, factors)], [{"bufferView": i, "mimeType": "image/png"} for i in range(2)]), blobs)
    elif mode == "datauri":
        uris = ["data:image/png;base64," + base64.b64encode(open(p, "rb").read()).decode() for p in a[2:4]]
        write(out, doc([material(0, 1)], [{"uri": u} for u in uris]))
    elif mode == "specgloss":
        m = {"name": "sg", "extensions": {"KHR_materials_pbrSpecularGlossiness": {
            "diffuseTexture": {"index": 0}, "specularGlossinessTexture": {"index": 1}}}}
        d = doc([m], [{"uri": rel(a[2])}, {"uri": rel(a[3])}])
        d["extensionsUsed"] = ["KHR_materials_pbrSpecularGlossiness"]
        write(out, d)
    elif mode == "factors":
        rgb = [float(x) for x in a[2].split(",")]
        write(out, doc([material(None, None, rgb + [float(a[3]), float(a[4])])], []))
    elif mode == "two":
        write(out, doc([dict(material(None, None, [0.3, 0.3, 0.3, 0.0, 0.8]), name="rock"),
                        dict(material(None, None, [1.0, 0.8, 0.3, 1.0, 0.3]), name="gold")], []))
    elif mode == "missing":
        write(out, doc([material(0, None)], [{"uri": "missing.png"}]))
    elif mode == "remote":
        write(out, doc([material(0, None)], [{"uri": "https://example.com/base.png"}]))
    else:
        sys.exit("mkgltf.py: unknown mode " + mode)


if __name__ == "__main__":
    main(sys.argv[1:])
