"""cspace's xacro expansion against ROS's own processor (python xacro from PyPI), element for
element and attribute for attribute, on the real descriptions in ../shared/robots.

Run by .ci/run after `cargo test` (which builds target/debug/cspace). Skips with a message
when ../shared/robots is absent (a user's clone does not have it).
"""
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
PROJECT = os.path.dirname(os.path.dirname(HERE))
ROBOTS = os.path.abspath(os.path.join(PROJECT, "..", "shared", "robots"))
CSPACE = os.path.join(PROJECT, "target", "debug", "cspace")

CASES = [
    ("ur_description/urdf/ur5.xacro", {}),
    ("ur_description/urdf/ur10.xacro", {}),
    ("franka_description/robots/panda/panda.urdf.xacro", {}),
    ("franka_description/robots/panda/panda.urdf.xacro", {"hand": "true"}),
    ("franka_description/robots/panda/panda.urdf.xacro", {"hand": "true", "gazebo": "true"}),
    ("franka_description/robots/fr3/fr3.urdf.xacro", {"hand": "true", "arm_id": "left"}),
    ("franka_description/robots/dual_panda/dual_panda_example.urdf.xacro", {}),
    ("panda_moveit_config/config/panda.srdf.xacro", {}),
    ("panda_moveit_config/config/panda.srdf.xacro", {"hand": "true", "arm_id": "fr3"}),
]


def canonical(element):
    return (
        element.tag,
        sorted(element.attrib.items()),
        (element.text or "").strip(),
        [canonical(c) for c in element if isinstance(c.tag, str)],
    )


def first_difference(ours, theirs, path=""):
    if ours[:3] != theirs[:3] or len(ours[3]) != len(theirs[3]):
        return f"{path or '/'}: ours {ours[:3]} ({len(ours[3])} children), python xacro {theirs[:3]} ({len(theirs[3])} children)"
    for i, (a, b) in enumerate(zip(ours[3], theirs[3])):
        found = first_difference(a, b, f"{path}/{a[0]}[{i}]")
        if found:
            return found
    return None


def main():
    if not os.path.isdir(ROBOTS):
        print(f"skipping: {ROBOTS} is not here (a user's clone does not have it)")
        return 0
    import xacro
    import xacro.substitution_args

    packages = {}
    for root, _, files in os.walk(ROBOTS):
        if "package.xml" in files:
            name = ET.parse(os.path.join(root, "package.xml")).getroot().findtext("name")
            packages[name] = root
    # Without ROS, python xacro cannot find packages; give it the same index cspace uses.
    xacro.substitution_args._eval_find = lambda name: packages[name]

    failures = 0
    for file, args in CASES:
        command = [CSPACE, "xacro", os.path.join(ROBOTS, file), "--package-path", ROBOTS]
        for k, v in args.items():
            command += ["--xacro-arg", f"{k}={v}"]
        ours = ET.fromstring(subprocess.run(command, check=True, capture_output=True).stdout)
        theirs = ET.fromstring(xacro.process_file(os.path.join(ROBOTS, file), mappings=dict(args)).toxml())
        difference = first_difference(canonical(ours), canonical(theirs))
        label = f"{file} {' '.join(f'{k}:={v}' for k, v in args.items())}".strip()
        if difference:
            failures += 1
            print(f"DIFFERS {label}\n  {difference}")
        else:
            print(f"identical {label} ({sum(1 for _ in ours.iter())} elements)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
