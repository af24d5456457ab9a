"""Helpers shared by the package's tests."""
import cspace


def coarse_example(directory, replacements):
    """The double-turret example written into `directory`, its task file's text edited by
    `replacements` (old: new) to a coarser grid; the task file's path."""
    path = cspace.write_example(directory)
    text = open(path).read()
    for old, new in replacements.items():
        text = text.replace(old, new)
    with open(path, "w") as f:
        f.write(text)
    return str(path)
