#!/usr/bin/env python3
"""Generates the field tables of the topic types from the IDL (docs/architecture.md, "Topics").

    idl_fields.py IDL OUT_HEADER

Reads the subset of IDL that idl/gustguard_topics.idl uses (modules, integer and string
constants, structs of primitives, fixed arrays and nested structs) and writes a C++ header with,
for every struct S:
  - fields::visit(const msg::S&, f): f(name, value) for every column, in declaration order,
    value an std::int64_t (integers, booleans), a double (float, double) or an std::string
    (char arrays, up to the first NUL);
  - fields::visit_mut(msg::S&, f): f(name, field) with the same names in the same order, field a
    reference to the member (an element of an array; a whole char array);
  - fields::Info<msg::S>: the struct's own members (kMembers, for the conversions' check in
    services/dds/src/io/convert.cpp), its columns with their CDR primitive (kColumns, for the
    test that walks serialized samples) and its maximum CDR size (kMaxCdrSize).

Column names: a member of struct type contributes its own columns, unprefixed (every sample's
Header). An array gives one column per element, `<member>_<i>[_<j>]`; a dimension whose bound is a
constant K for which a string constant `K + "Names"` exists (kNx -> kNxNames, comma-separated) is
labelled by those names instead of the index, and a one-dimensional array with named elements
gives just the names (State.x: h, alpha, ...; Plan.x: x_0_h ...).

Anything outside that subset, and two fastddsgen 2.3.0 pitfalls, stop the build with the IDL's
file and line: an array bound must name its constants with their scope (fastddsgen copies the
text into out-of-class definitions in the .cxx, where an unscoped name does not resolve), and a
dimension of a multi-dimensional array that is an expression must be parenthesised (fastddsgen
multiplies the dimensions' texts without parentheses: [k + 1][n] became k + 1 * n, an undersized
maximum CDR size).
"""

import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from idl_parse import Idl, IdlError  # noqa: E402


def cpp_string(s):
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def visit_body(groups, mutable):
    """f(name, value) per column; mutable: f(name, field&) with the member itself."""
    out = []
    for acc, prim, bounds, _, _ in groups:
        if prim == "kChars":
            out.append(f"  f(n[k++], {acc});" if mutable else f"  f(n[k++], chars({acc}));")
            continue
        kind = "double" if prim in ("kFloat", "kDouble") else "std::int64_t"
        indent = "  "
        for d, b in enumerate(bounds):
            out.append(f"{indent}for (std::size_t i{d} = 0; i{d} < {b}; ++i{d})")
            indent += "  "
        idx = "".join(f"[i{d}]" for d in range(len(bounds)))
        value = f"{acc}{idx}" if mutable else f"static_cast<{kind}>({acc}{idx})"
        out.append(f"{indent}f(n[k++], {value});")
    return out


def generate(idl, idl_name):
    lines = [
        "#pragma once",
        f"// Generated from {idl_name} by cmake/idl_fields.py at build time: do not edit.",
        "#include <array>",
        "#include <cstddef>",
        "#include <cstdint>",
        "#include <string>",
        "#include <string_view>",
        "",
        '#include "gustguard_topics.h"',
        "",
        "namespace gustguard::dds::fields {",
        "",
        "// The CDR primitive behind a column; kChars: a char array, `count` bytes.",
        "enum class Prim : std::uint8_t {",
        "  kBool, kChar, kOctet, kInt16, kUInt16, kInt32, kUInt32, kInt64, kUInt64, kFloat, kDouble,",
        "  kChars",
        "};",
        "struct Column {",
        "  std::string_view name;",
        "  Prim prim;",
        "  std::size_t count;",
        "};",
        "",
        "template <class Msg>",
        "struct Info;",
        "",
        "template <std::size_t N>",
        "std::string chars(const std::array<char, N>& a) {",
        "  std::size_t n = 0;",
        "  while (n < N && a[n] != '\\0') ++n;",
        "  return std::string(a.data(), n);",
        "}",
        "",
    ]
    for key in idl.order:
        s = idl.structs[key]
        cols = idl.columns(key)
        names = [c[0] for c in cols]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise IdlError(f"{idl.path}:{s.line}: {s.name} has duplicate columns {sorted(dup)}")
        cpp = s.cpp
        lines += [
            "template <>",
            f"struct Info<{cpp}> {{",
            f"  static constexpr std::string_view kName = {cpp_string(s.name)};",
            f"  static constexpr std::array<std::string_view, {len(s.members)}> kMembers = {{",
            "      " + ", ".join(cpp_string(m[0]) for m in s.members) + "};",
            f"  static constexpr std::size_t kMaxCdrSize = {idl.max_cdr_size(key)};",
            f"  static constexpr std::array<Column, {len(cols)}> kColumns = {{{{",
        ]
        for name, prim, count in cols:
            lines.append(f"      {{{cpp_string(name)}, Prim::{prim}, {count}}},")
        lines += [
            "  }};",
            "  static const std::array<std::string, kColumns.size()>& names() {",
            "    static const std::array<std::string, kColumns.size()> n = [] {",
            "      std::array<std::string, kColumns.size()> a;",
            "      for (std::size_t i = 0; i < a.size(); ++i) a[i] = std::string(kColumns[i].name);",
            "      return a;",
            "    }();",
            "    return n;",
            "  }",
            "};",
            "",
            "template <class F>",
            f"void visit(const {cpp}& m, F&& f) {{",
            f"  const auto& n = Info<{cpp}>::names();",
            "  std::size_t k = 0;",
        ]
        lines += visit_body(idl.groups(key), mutable=False)
        lines += [
            "}",
            "",
            "template <class F>",
            f"void visit_mut({cpp}& m, F&& f) {{",
            f"  const auto& n = Info<{cpp}>::names();",
            "  std::size_t k = 0;",
        ]
        lines += visit_body(idl.groups(key), mutable=True)
        lines += ["}", ""]
    lines += ["}  // namespace gustguard::dds::fields", ""]
    return "\n".join(lines)


def main(argv):
    if len(argv) != 3:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    try:
        idl = Idl(argv[1])
        text = generate(idl, argv[1].split("/")[-1])
    except IdlError as e:
        print(f"idl_fields.py: {e}", file=sys.stderr)
        return 2
    try:
        with open(argv[2], encoding="utf-8") as f:
            if f.read() == text:
                return 0  # unchanged: nothing that includes it rebuilds
    except FileNotFoundError:
        pass
    with open(argv[2], "w", encoding="utf-8") as f:
        f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
