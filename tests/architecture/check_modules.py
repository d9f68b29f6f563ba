#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The module rule of docs/architecture.md#the-dependency-rule, checked on the sources.

Every folder of libprobe/src/ is a module (plugins/<name>/ each one of its own), every public
header of libprobe/include/probe/ belongs to one module (PUBLIC_HEADERS below), and a file may
include headers of its own module and of the modules its module points at (ARROWS). libprobe
includes nothing of tools/ or of the command-line parser. Exit 0 when the rule holds; otherwise
one line per violation and exit 1.

    check_modules.py [REPO_ROOT]
"""
import os
import re
import sys

# What each module may include besides itself (docs/architecture.md#modules).
ARROWS = {
    "core": set(),
    "sun": {"core"},
    "sh": {"core", "sun"},
    "scene": {"core"},
    "shadow": {"core", "scene"},
    "image": {"core", "sh", "sun"},
    "diff": {"core", "sh", "scene", "shadow"},
    "specular": {"core", "sh"},
    "plugins/exr": {"core", "image"},
    "plugins/oiio": {"core", "image"},
    "plugins/ocio": {"core", "image"},
    "plugins/tbb": {"core"},
}

# The module of each public header.
PUBLIC_HEADERS = {
    "error.h": "core",
    "envmap_layout.h": "core",
    "parallel.h": "core",
    "exr_image.h": "core",
    "sun.h": "sun",
    "sh.h": "sh",
    "sun_irradiance.h": "sh",
    "sh_profiles.h": "sh",
    "irradiance.h": "sh",
    "scene.h": "scene",
    "sh_document.h": "sh",
    "gltf_scene.h": "scene",
    "shadow_raster.h": "shadow",
    "bvh.h": "shadow",
    "shadow_bake.h": "shadow",
    "shadow_sidecar.h": "shadow",
    "diff.h": "diff",
    "specular.h": "specular",
    "image_io.h": "image",
    "color.h": "image",
    "env_input.h": "image",
    "ktx2.h": "image",
    "ibl_export.h": "image",
}

FORBIDDEN = [re.compile(r"^CLI/"), re.compile(r"^cli_common\.h$")]
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)


def module_of_private(path):
    """libprobe/src-relative include path -> module, or None when it is no module's."""
    parts = path.split("/")
    if len(parts) >= 3 and parts[0] == "plugins":
        return "plugins/" + parts[1]
    if len(parts) >= 2 and parts[0] in ARROWS:
        return parts[0]
    return None


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    src = os.path.join(root, "libprobe", "src")
    inc = os.path.join(root, "libprobe", "include", "probe")
    problems = []

    files = []  # (repo-relative path, module)
    for dirpath, _, names in os.walk(src):
        rel = os.path.relpath(dirpath, src).replace(os.sep, "/")
        for n in sorted(names):
            if not n.endswith((".cpp", ".h")):
                continue
            mod = module_of_private(rel + "/" + n)
            if mod is None:
                problems.append(f"libprobe/src/{rel}/{n}: not in a module folder ({', '.join(sorted(ARROWS))})")
                continue
            files.append((os.path.join(dirpath, n), mod))
    for n in sorted(os.listdir(inc)):
        if n not in PUBLIC_HEADERS:
            problems.append(f"libprobe/include/probe/{n}: public header of no module (add it to PUBLIC_HEADERS)")
            continue
        files.append((os.path.join(inc, n), PUBLIC_HEADERS[n]))

    for path, mod in files:
        text = open(path, encoding="utf-8").read()
        shown = os.path.relpath(path, root)
        for kind, target in INCLUDE.findall(text):
            if any(p.search(target) for p in FORBIDDEN):
                problems.append(f"{shown}: includes {target}: libprobe knows no command line")
                continue
            if kind == "<" and target.startswith("probe/"):
                dep = PUBLIC_HEADERS.get(target[len("probe/"):])
                if dep is None:
                    problems.append(f"{shown}: includes {target}, which is no public header")
                    continue
            elif kind == '"':
                dep = module_of_private(target)
                if dep is None:
                    support = os.path.join(root, "tests", "support", target)
                    if path.endswith("_test.cpp") and os.path.exists(support):
                        continue  # test helpers (tests/support) serve every module's tests
                    if "/" in target or not os.path.exists(os.path.join(os.path.dirname(path), target)):
                        problems.append(f"{shown}: includes \"{target}\", not a module path (write \"<module>/{target}\")")
                    continue
            else:
                continue
            if dep != mod and dep not in ARROWS[mod]:
                problems.append(f"{shown}: module {mod} includes {target} of module {dep} (allowed: {', '.join(sorted(ARROWS[mod])) or 'none'})")

    for p in problems:
        print(p)
    print(f"check_modules: {len(files)} files, {len(problems)} violation(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
