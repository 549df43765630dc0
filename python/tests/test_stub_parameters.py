"""The type stubs' copies of the controller parameter table, and the keyword docs, against the
built module: ``mypy.stubtest`` cannot see through ``**params``, so ``_Tuning`` and
``_Parameters`` in ``_native.pyi`` (hand-written copies of ``harness::ControllerParams``) are
compared here with ``idlearn.default_parameters()`` name by name, and their types with what
the Rust side refuses; and the docstrings of ``run_case`` and ``bench`` must name every keyword
their signatures take."""

from __future__ import annotations

import ast
import re
from pathlib import Path
from typing import Any

import pytest

import idlearn

STUB = Path(idlearn.__file__).parent / "_native.pyi"

#: What the Rust side calls each stub type when it refuses a value of another type.
RUST_TYPES = {float: "f64", int: "usize", str: "variant", bool: "a boolean"}


def stub_module() -> ast.Module:
    return ast.parse(STUB.read_text())


def stub_class(name: str) -> ast.ClassDef:
    (found,) = [n for n in stub_module().body if isinstance(n, ast.ClassDef) and n.name == name]
    return found


def aliases() -> dict[str, ast.expr]:
    """The stub's module-level type aliases (``_NetInput = Literal[...]``)."""
    return {
        n.targets[0].id: n.value
        for n in stub_module().body
        if isinstance(n, ast.Assign) and isinstance(n.targets[0], ast.Name)
    }


def fields(name: str) -> dict[str, ast.expr]:
    """The annotated fields of the stub's TypedDict ``name``, in order."""
    return {
        n.target.id: n.annotation
        for n in stub_class(name).body
        if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)
    }


def meaning(annotation: ast.expr) -> tuple[set[Any], bool]:
    """What an annotation admits: the Python types and literal values (``None`` aside), and
    whether it admits ``None``. ``NotRequired[T]`` is ``T``."""
    if isinstance(annotation, ast.BinOp) and isinstance(annotation.op, ast.BitOr):
        left, left_none = meaning(annotation.left)
        right, right_none = meaning(annotation.right)
        return left | right, left_none or right_none
    if isinstance(annotation, ast.Constant) and annotation.value is None:
        return set(), True
    if isinstance(annotation, ast.Name):
        if annotation.id in aliases():
            return meaning(aliases()[annotation.id])
        return {{"float": float, "int": int, "str": str, "bool": bool}[annotation.id]}, False
    if isinstance(annotation, ast.Subscript) and isinstance(annotation.value, ast.Name):
        if annotation.value.id == "NotRequired":
            return meaning(annotation.slice)
        if annotation.value.id == "Literal":
            elements = annotation.slice
            values = elements.elts if isinstance(elements, ast.Tuple) else [elements]
            return {ast.literal_eval(v) for v in values}, False
    raise AssertionError(
        f"_native.pyi: an annotation this test cannot read: {ast.dump(annotation)}"
    )


def not_required(name: str) -> set[str]:
    return {
        key
        for key, annotation in fields(name).items()
        if isinstance(annotation, ast.Subscript)
        and isinstance(annotation.value, ast.Name)
        and annotation.value.id == "NotRequired"
    }


def refusal(name: str, value: Any) -> str:
    with pytest.raises(idlearn.InputError) as refused:
        idlearn.parameters_toml(**{name: value})
    return str(refused.value)


def test_tuning_names_every_parameter_in_the_tables_order() -> None:
    assert list(fields("_Tuning")) == list(idlearn.default_parameters())
    assert list(fields("_Parameters")) == list(idlearn.default_parameters())


@pytest.mark.parametrize("typed_dict", ["_Tuning", "_Parameters"])
def test_each_parameter_has_its_types_and_values(typed_dict: str) -> None:
    defaults = idlearn.default_parameters()
    for name, annotation in fields(typed_dict).items():
        admitted, takes_none = meaning(annotation)
        # a keyword left `None` is its default; a summary or a parameter file holds values only
        assert takes_none == (typed_dict == "_Tuning"), name
        literals = {v for v in admitted if isinstance(v, str)}
        if literals:
            # the stub's literals are exactly the values the Rust enum names when it refuses one
            message = refusal(name, "no-such-value")
            assert set(re.findall(r"`([a-z-]+)`", message.split("expected", 1)[1])) == literals
            assert defaults[name] in literals
            continue
        (python_type,) = admitted
        assert type(defaults[name]) is python_type, name
        # the Rust field's type, as its refusal of a value of another type names it
        other = "text" if python_type is not str else 1.0
        assert f"expected {RUST_TYPES[python_type]}" in refusal(name, other), name


def test_a_summary_leaves_out_just_the_not_required_parameters() -> None:
    report = idlearn.bench(cases=[1], controllers=["backstepping"], trajectories=1)
    recorded = set(report.summary["parameters"])
    assert recorded == set(fields("_Parameters")) - not_required("_Parameters")


def signature_names(function: Any) -> tuple[list[str], bool]:
    """The names of ``function``'s parameters from its ``__text_signature__`` (pyo3 functions
    have no ``__signature__``), and whether it takes ``**params``."""
    tree = ast.parse(f"def f{function.__text_signature__}: pass")
    (definition,) = tree.body
    assert isinstance(definition, ast.FunctionDef)
    arguments = definition.args
    names = [a.arg for a in [*arguments.posonlyargs, *arguments.args, *arguments.kwonlyargs]]
    return names, arguments.kwarg is not None


@pytest.mark.parametrize("function", [idlearn.run_case, idlearn.bench], ids=lambda f: f.__name__)
def test_the_docstring_names_every_keyword(function: Any) -> None:
    names, takes_params = signature_names(function)
    assert takes_params
    doc = function.__doc__
    missing = [n for n in names if f"`{n}`" not in doc]
    # run_case lists the request's keywords and the controller parameters; the others say
    # they are run_case's
    if function is idlearn.run_case:
        missing += [n for n in idlearn.REQUEST_KEYWORDS if f"`{n}`" not in doc]
        missing += [n for n in idlearn.default_parameters() if f"`{n}`" not in doc]
    else:
        assert "those of `run_case`" in doc
    assert not missing, f"{function.__name__}'s docstring does not name {missing}"
