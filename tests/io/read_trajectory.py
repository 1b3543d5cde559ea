"""Reads a vibrobed trajectory the way other programs do and prints it as JSON, so that the
C++ tests can compare it with the snapshots the run produced.

    read_trajectory.py h5md FILE.h5     every group and dataset (h5py): attributes, shape,
                                        dtype, values, and the HDF5 object address (hard
                                        links share one)
    read_trajectory.py vtk FILE.pvd     the collection and every frame it lists (xml.etree):
                                        field data, piece attributes, point data, points,
                                        vertex cells

Floats are printed with repr (shortest round trip), so values compare exactly.
"""
import json
import os
import sys
import xml.etree.ElementTree as ET


def plain(value):
    """numpy and bytes values as JSON-able Python values."""
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if hasattr(value, "tolist"):
        return plain(value.tolist())
    if isinstance(value, list):
        return [plain(v) for v in value]
    return value


def read_h5md(path):
    import h5py

    objects = {}

    def walk(group, prefix):
        for name in group:
            obj = group[name]
            key = prefix + name
            entry = {
                "attrs": {k: plain(v) for k, v in obj.attrs.items()},
                "address": h5py.h5o.get_info(obj.id).addr,
            }
            if isinstance(obj, h5py.Dataset):
                entry["kind"] = "dataset"
                entry["shape"] = list(obj.shape)
                entry["dtype"] = obj.dtype.str
                entry["values"] = plain(obj[()])
            else:
                entry["kind"] = "group"
                walk(obj, key + "/")
            objects[key] = entry

    with h5py.File(path, "r") as f:
        objects["/"] = {"attrs": {k: plain(v) for k, v in f.attrs.items()}, "kind": "group"}
        walk(f, "")
    return objects


def data_array(element):
    values = [float(x) if element.get("type", "").startswith("Float") else int(x)
              for x in (element.text or "").split()]
    return {
        "type": element.get("type"),
        "components": int(element.get("NumberOfComponents", "1")),
        "values": values,
    }


def read_vtp(path):
    root = ET.parse(path).getroot()
    poly = root.find("PolyData")
    piece = poly.find("Piece")
    return {
        "type": root.get("type"),
        "field": {a.get("Name"): data_array(a) for a in poly.find("FieldData")},
        "piece": dict(piece.attrib),
        "point_data": {a.get("Name"): data_array(a) for a in piece.find("PointData")},
        "points": data_array(piece.find("Points").find("DataArray")),
        "verts": {a.get("Name"): data_array(a) for a in piece.find("Verts")},
    }


def read_vtk(path):
    root = ET.parse(path).getroot()
    base = os.path.dirname(path)
    frames = []
    for ds in root.find("Collection").findall("DataSet"):
        frames.append({
            "timestep": float(ds.get("timestep")),
            "file": ds.get("file"),
            "frame": read_vtp(os.path.join(base, ds.get("file"))),
        })
    return {"type": root.get("type"), "frames": frames}


def main():
    kind, path = sys.argv[1], sys.argv[2]
    data = read_h5md(path) if kind == "h5md" else read_vtk(path)
    json.dump(data, sys.stdout)


if __name__ == "__main__":
    main()
