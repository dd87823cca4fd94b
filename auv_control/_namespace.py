"""How the packages build their public namespaces from their modules' ``__all__``.

A subpackage imports its modules and copies their names (:func:`public_names`).
The top level does not import its subpackages: python-control, scipy and
matplotlib take about a second to import, so ``import auv_control`` only
reads which module owns each name from the sources (:func:`static_names`) and
imports that module when the name is first used (:func:`lazy_namespace`,
PEP 562).
"""

import ast
import importlib
import os
import re


def public_names(package, modules, namespace):
    """Import `modules` of `package`, copy their public names into `namespace`, return them.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    modules : sequence of str
        Its modules (or subpackages), in import order.
    namespace : dict
        The package's ``globals()``.

    Returns
    -------
    list of str
        The union of the modules' ``__all__``, in order: the package's ``__all__``.
    """
    names = []
    for name in modules:
        module = importlib.import_module(f".{name}", package)
        for public in module.__all__:
            namespace[public] = getattr(module, public)
        names += module.__all__
    return names


def _literal(path, variable):
    """The literal list or tuple of strings first assigned to `variable` in the file `path`.

    The assignment is found at the start of a line and read up to its end with
    :func:`ast.literal_eval`: much quicker than parsing the whole module.
    """
    with open(path, encoding="utf-8") as file:
        text = file.read()
    match = re.search(rf"^{variable}\s*(:[^=\n]*)?=", text, re.MULTILINE)
    lines = text[match.end():].splitlines() if match else []
    for end in range(1, len(lines) + 1):
        try:
            value = ast.literal_eval("\n".join(lines[:end]).strip())
        except SyntaxError:  # the expression goes on on the next line
            continue
        except ValueError:  # not a literal: a name, a call
            break
        if isinstance(value, (list, tuple)) and all(isinstance(v, str) for v in value):
            return tuple(value)
        break
    raise ValueError(
        f"{path}: {variable} must be assigned a literal list or tuple of strings "
        "(auv_control's top level reads it without importing the module)"
    )


def static_names(directory, subpackages):
    """Which module owns each public name, read from the sources without importing them.

    The same names, in the same order, as the subpackages' ``__all__`` built by
    :func:`public_names`: each subpackage's ``_MODULES``, then each module's
    ``__all__``.

    Parameters
    ----------
    directory : str
        The package's folder.
    subpackages : sequence of str
        Its subpackages, in import order.

    Returns
    -------
    dict
        ``{name: module}``, the module relative to the package
        (``'simulation.response'``), in the order of the package's ``__all__``.

    Raises
    ------
    ValueError
        If a subpackage's ``_MODULES`` or a module's ``__all__`` is not a
        literal list or tuple of strings.
    """
    owners = {}
    for subpackage in subpackages:
        folder = os.path.join(directory, subpackage)
        for module in _literal(os.path.join(folder, "__init__.py"), "_MODULES"):
            for name in _literal(os.path.join(folder, f"{module}.py"), "__all__"):
                owners[name] = f"{subpackage}.{module}"
    return owners


def lazy_namespace(package, subpackages, namespace):
    """The module ``__getattr__`` and ``__dir__`` (PEP 562) of a package that imports on use.

    ``__all__`` and the owner of each name come from :func:`static_names`, read
    on the first look-up; a public name imports its module then, a subpackage
    is imported when it is first used as an attribute. Each value is kept in
    `namespace`, so a name is looked up once.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    subpackages : sequence of str
        Its subpackages, in import order.
    namespace : dict
        The package's ``globals()``.

    Returns
    -------
    tuple of callable
        ``(__getattr__, __dir__)``.
    """
    owners = {}

    def table():
        if not owners:
            owners.update(static_names(os.path.dirname(namespace["__file__"]), subpackages))
        return owners

    def __getattr__(name):
        if name == "__all__":
            value = list(table())
        elif name in subpackages:
            value = importlib.import_module(f".{name}", package)
        elif not name.startswith("_") and name in table():
            value = getattr(importlib.import_module(f".{owners[name]}", package), name)
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        namespace[name] = value
        return value

    def __dir__():
        return sorted({*namespace, *subpackages, *table()})

    return __getattr__, __dir__
