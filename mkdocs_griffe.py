"""griffe extension for the API reference (mkdocstrings): adapt primer's docstring conventions.

Only the rendering changes; the source files are not touched.

* Sphinx roles (``:func:`name```, ``:class:`~pkg.Name```, ``:mod:`.module```), which Markdown would
  print literally, become the name in code, linked to its page when the name resolves to an object
  of primer that the API reference shows (an *optional* autorefs link: a name that is not on the site
  stays plain code, never a broken link or a strict-build error).
* In a NumPy ``Parameters`` section primer writes ``name : what it is [unit]``: prose, not a type.
  Such a line becomes ``name`` with the prose as its description (the type column then shows the
  signature's annotation), and ``a, b, c`` (names without text) becomes one entry per name.
* A paragraph of ``>>>`` lines (a doctest outside an Examples section), which Markdown would show
  as nested quotes, becomes a ``pycon`` code block, without its ``# doctest:`` flags.
* The star of an effective property written after a one-letter symbol (``Y*``, ``m*``, ``R*``) is
  escaped outside code, so that two of them do not pair up into Markdown emphasis; ``*words*``
  remain emphasis.
"""
from __future__ import annotations

import re

import griffe

ROLE = re.compile(r":(?:py:)?(?:func|class|mod|meth|attr|data|exc|obj|const):`(?P<target>[^`]+)`")


def _exists(loader, path: str) -> bool:
    try:
        loader.modules_collection[path]
    except (KeyError, ValueError, AttributeError, griffe.AliasResolutionError, griffe.CyclicAliasError):
        return False
    return True


def _resolve(obj, loader, name: str) -> str | None:
    """Full path of ``name`` as Sphinx would look it up from ``obj``, or None."""
    module = obj if obj.is_module else obj.module
    scopes = [module.path]                              # the module, then its packages upwards
    while "." in scopes[-1]:
        scopes.append(scopes[-1].rsplit(".", 1)[0])
    if name.startswith("."):
        name = name.lstrip(".")
        if module.is_package:
            candidates = [f"{s}.{name}" for s in scopes]
        else:
            candidates = [f"{s}.{name}" for s in scopes[1:]] + [f"{module.path}.{name}"]
    else:
        first, _, rest = name.partition(".")
        candidates = []
        try:
            head = obj.resolve(first)
            candidates.append(f"{head}.{rest}" if rest else head)
        except (griffe.NameResolutionError, AttributeError):
            pass
        candidates += [name] + [f"{s}.{name}" for s in scopes]
    for path in candidates:
        if _exists(loader, path):
            target = loader.modules_collection[path]
            if target.is_alias:                         # a re-export: link to where it is documented
                try:
                    return target.final_target.path
                except (griffe.AliasResolutionError, griffe.CyclicAliasError):
                    return path
            return path
    return None


CODE_SPAN = re.compile(r"(`+).+?\1", re.S)
SYMBOL_STAR = re.compile(r"(?<![\w*\\])([A-Za-z])\*")


def _doctest_blocks(text: str) -> str:
    def fence(match):
        body = re.sub(r"\s*# doctest:.*$", "", match.group(0), flags=re.M)
        return f"```pycon\n{body}\n```"
    return re.sub(r"(?m)^>>> .*(?:\n(?:>>>|\.\.\.) ?.*)*", fence, text)


def _escape_symbol_stars(text: str) -> str:
    out, code = [], False
    for block in re.split(r"(\n\s*\n)", text):           # paragraphs; indented or fenced ones are code
        if block.lstrip("\n").startswith("    ") or block.strip().startswith(("```", ">>>")) or code:
            code ^= block.count("```") % 2 == 1
            out.append(block)
            continue
        code = block.count("```") % 2 == 1
        pos = 0
        for span in CODE_SPAN.finditer(block):
            out += [SYMBOL_STAR.sub(r"\1\\*", block[pos:span.start()]), span.group(0)]
            pos = span.end()
        out.append(SYMBOL_STAR.sub(r"\1\\*", block[pos:]))
    return "".join(out)


PARAM_LINE = re.compile(r"^(?P<names>[A-Za-z_*][\w*]*(?:\s*,\s*[A-Za-z_*][\w*]*)*)(?:\s+:\s*(?P<text>.*))?$")


def _parameters_as_descriptions(text: str) -> str:
    lines = text.split("\n")
    out, inside = [], False
    for i, line in enumerate(lines):
        stripped = line.strip()
        if i + 1 < len(lines) and re.fullmatch(r"-{3,}", lines[i + 1].strip() or "x"):
            inside = stripped in ("Parameters", "Other Parameters")
        elif inside and stripped and not re.fullmatch(r"-{3,}", stripped) and line == line.lstrip():
            match = PARAM_LINE.match(stripped)
            if match:
                names = [n.strip() for n in match["names"].split(",")]
                if match["text"]:
                    out += [", ".join(names), "    " + match["text"]]
                else:
                    out += names
                continue
        out.append(line)
    return "\n".join(out)


class PrimerDocstrings(griffe.Extension):
    def on_object(self, *, obj, loader, **kwargs):
        if obj.is_alias or obj.docstring is None:
            return
        if "----" in obj.docstring.value:
            obj.docstring.value = _parameters_as_descriptions(obj.docstring.value)

        def replace(match):
            target = match["target"].strip()
            shown = target.lstrip("~").lstrip(".")
            if target.startswith("~"):
                shown = shown.rsplit(".", 1)[-1]
            path = _resolve(obj, loader, target.lstrip("~"))
            if path is None:
                return f"`{shown}`"
            return f'<autoref identifier="{path}" optional><code>{shown}</code></autoref>'

        text = ROLE.sub(replace, obj.docstring.value)
        if ">>> " in text:
            text = _doctest_blocks(text)
        obj.docstring.value = _escape_symbol_stars(text)
