"""The build backend of the bytewrist package (PEP 517), standard library only: pip builds the
wheel with it without fetching anything (no setuptools, no wheel, no index), so `pip install
./python` works offline in a fresh virtual environment. It packs bytewrist/ and the module
bytewrist_client.py as a pure-Python wheel with the [project] metadata of pyproject.toml."""

import base64
import hashlib
import io
import os
import re
import tarfile
import zipfile

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FILES = ["bytewrist_client.py"] + sorted(
    os.path.join("bytewrist", n) for n in os.listdir(os.path.join(HERE, "bytewrist"))
    if n.endswith(".py") or n == "py.typed")


def _project():
    """name, version, description, requires-python and classifiers of [project] (a reader of
    the few plain keys it holds: tomllib is not in every supported Python)."""
    with open(os.path.join(HERE, "pyproject.toml")) as f:
        text = f.read()
    section = re.search(r"^\[project\]\n(.*?)(?=^\[|\Z)", text, re.M | re.S).group(1)
    values = dict(re.findall(r'^([a-z-]+) = "([^"]*)"$', section, re.M))
    values["classifiers"] = re.findall(r'"([^"]+)"', re.search(
        r"^classifiers = \[(.*?)\]", section, re.M | re.S).group(1))
    return values


def _metadata():
    p = _project()
    lines = ["Metadata-Version: 2.1", "Name: " + p["name"], "Version: " + p["version"],
             "Summary: " + p["description"], "Requires-Python: " + p["requires-python"]]
    lines += ["Classifier: " + c for c in p["classifiers"]]
    return p, "\n".join(lines) + "\n"


def _dist_info(p):
    return "%s-%s.dist-info" % (p["name"], p["version"])


def _record_line(name, data):
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return "%s,sha256=%s,%d" % (name, digest, len(data))


def get_requires_for_build_wheel(config_settings=None):
    return []


def get_requires_for_build_sdist(config_settings=None):
    return []


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):
    p, metadata = _metadata()
    folder = os.path.join(metadata_directory, _dist_info(p))
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "METADATA"), "w") as f:
        f.write(metadata)
    return _dist_info(p)


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    p, metadata = _metadata()
    name = "%s-%s-py3-none-any.whl" % (p["name"], p["version"])
    info = _dist_info(p)
    entries = []
    for path in FILES:
        with open(os.path.join(HERE, path), "rb") as f:
            entries.append((path.replace(os.sep, "/"), f.read()))
    entries.append((info + "/METADATA", metadata.encode()))
    entries.append((info + "/WHEEL", b"Wheel-Version: 1.0\nGenerator: bytewrist_backend\n"
                    b"Root-Is-Purelib: true\nTag: py3-none-any\n"))
    entries.append((info + "/top_level.txt", b"bytewrist\nbytewrist_client\n"))
    record = "".join(_record_line(n, d) + "\n" for n, d in entries) + info + "/RECORD,,\n"
    with zipfile.ZipFile(os.path.join(wheel_directory, name), "w", zipfile.ZIP_DEFLATED) as whl:
        for n, d in entries + [(info + "/RECORD", record.encode())]:
            whl.writestr(n, d)
    return name


def build_sdist(sdist_directory, config_settings=None):
    p, metadata = _metadata()
    base = "%s-%s" % (p["name"], p["version"])
    name = base + ".tar.gz"
    with tarfile.open(os.path.join(sdist_directory, name), "w:gz") as tar:
        for path in FILES + ["pyproject.toml", os.path.join("_backend", "bytewrist_backend.py")]:
            tar.add(os.path.join(HERE, path), arcname=os.path.join(base, path))
        info = tarfile.TarInfo(os.path.join(base, "PKG-INFO"))
        info.size = len(metadata.encode())
        tar.addfile(info, io.BytesIO(metadata.encode()))
    return name
