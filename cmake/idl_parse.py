"""The subset of IDL that idl/gustguard_topics.idl uses, parsed (for cmake/idl_fields.py).

Modules, integer and string constants, structs of primitives, fixed arrays and nested structs;
anything else, and the two fastddsgen 2.3.0 pitfalls that idl_fields.py's docstring names, raise
IdlError with the IDL's file and line. Idl(path) gives the structs, their columns (groups) and
their maximum CDR sizes.
"""

import re

PRIMITIVES = {
    # IDL type: (CDR primitive, size [bytes], C++ value kind of the column)
    "boolean": ("kBool", 1, "int"),
    "char": ("kChar", 1, "int"),
    "octet": ("kOctet", 1, "int"),
    "short": ("kInt16", 2, "int"),
    "unsigned short": ("kUInt16", 2, "int"),
    "long": ("kInt32", 4, "int"),
    "unsigned long": ("kUInt32", 4, "int"),
    "long long": ("kInt64", 8, "int"),
    "unsigned long long": ("kUInt64", 8, "int"),
    "float": ("kFloat", 4, "double"),
    "double": ("kDouble", 8, "double"),
}
TYPE_WORDS = {"unsigned", "short", "long", "boolean", "char", "octet", "float", "double"}


class IdlError(Exception):
    pass


class Tokens:
    TOKEN = re.compile(
        r'\s+|//[^\n]*|/\*.*?\*/|"(?:[^"\\]|\\.)*"|[A-Za-z_][A-Za-z0-9_]*(?:::[A-Za-z_][A-Za-z0-9_]*)*'
        r"|::[A-Za-z_][A-Za-z0-9_]*(?:::[A-Za-z_][A-Za-z0-9_]*)*|0[xX][0-9A-Fa-f]+|[0-9]+|<<|>>|.",
        re.S)

    def __init__(self, path, text):
        self.path = path
        self.toks = []  # (text, line)
        line = 1
        pos = 0
        while pos < len(text):
            m = self.TOKEN.match(text, pos)
            t = m.group(0)
            if not (t.isspace() or t.startswith("//") or t.startswith("/*")):
                self.toks.append((t, line))
            line += t.count("\n")
            pos = m.end()
        self.i = 0

    def peek(self, k=0):
        j = self.i + k
        return self.toks[j][0] if j < len(self.toks) else None

    def line(self):
        j = min(self.i, len(self.toks) - 1)
        return self.toks[j][1] if self.toks else 1

    def next(self):
        if self.i >= len(self.toks):
            raise self.error("unexpected end of file")
        t = self.toks[self.i][0]
        self.i += 1
        return t

    def expect(self, t):
        got = self.next()
        if got != t:
            self.i -= 1
            raise self.error(f"expected '{t}', found '{got}'")

    def error(self, msg):
        return IdlError(f"{self.path}:{self.line()}: {msg}")


class Struct:
    def __init__(self, name, scope, line):
        self.name = name
        self.scope = scope  # ["gustguard", "msg"]
        self.line = line
        self.members = []  # (name, type, [(dim value, dim text, bound constant or None)])

    @property
    def cpp(self):
        return "::".join(self.scope + [self.name])


class Idl:
    def __init__(self, path):
        self.path = path
        with open(path, encoding="utf-8") as f:
            self.t = Tokens(path, f.read())
        self.consts = {}  # scoped name -> value (int or str)
        self.structs = {}  # scoped name -> Struct
        self.order = []
        self.parse_body([], top=True)

    # --- grammar -----------------------------------------------------------------------------
    def parse_body(self, scope, top=False):
        t = self.t
        while True:
            tok = t.peek()
            if tok is None:
                if not top:
                    raise t.error("unterminated module")
                return
            if tok == "}":
                if top:
                    raise t.error("unbalanced '}'")
                return
            if tok == "module":
                t.next()
                name = t.next()
                t.expect("{")
                self.parse_body(scope + [name])
                t.expect("}")
                t.expect(";")
            elif tok == "const":
                self.parse_const(scope)
            elif tok == "struct":
                self.parse_struct(scope)
            else:
                raise t.error(f"'{tok}' is not supported by cmake/idl_fields.py (modules, "
                              "constants and structs only)")

    def parse_type(self):
        t = self.t
        words = []
        while t.peek() in TYPE_WORDS:
            words.append(t.next())
        if words:
            name = " ".join(words)
            if name not in PRIMITIVES:
                raise t.error(f"type '{name}' is not supported")
            return name
        tok = t.next()
        if tok == "string":
            return "string"
        if not re.match(r"^(::)?[A-Za-z_]", tok):
            raise t.error(f"expected a type, found '{tok}'")
        return tok

    def parse_const(self, scope):
        t = self.t
        t.expect("const")
        typ = self.parse_type()
        name = t.next()
        t.expect("=")
        start = t.i
        while t.peek() != ";":
            t.next()
        expr = [tok for tok, _ in t.toks[start:t.i]]
        t.expect(";")
        if typ == "string":
            if len(expr) != 1 or not expr[0].startswith('"'):
                raise t.error(f"string constant {name} must be one string literal")
            value = expr[0][1:-1]
        elif typ in PRIMITIVES and PRIMITIVES[typ][2] == "int" and typ != "boolean":
            value = self.eval_int(expr, scope)
        else:
            raise t.error(f"constant {name} of type '{typ}' is not supported")
        self.consts["::".join(scope + [name])] = value

    def parse_struct(self, scope):
        t = self.t
        t.expect("struct")
        line = t.line()
        s = Struct(t.next(), scope, line)
        if t.peek() == ":":
            raise t.error("struct inheritance is not supported")
        t.expect("{")
        seen = set()
        while t.peek() != "}":
            if t.peek() and t.peek().startswith("@"):
                raise t.error("annotations are not supported (fastddsgen 2.3.0 rejects "
                              "declarations of its own)")
            typ = self.parse_type()
            if typ == "string":
                raise t.error("unbounded strings are not supported: the types are fixed-size")
            if typ not in PRIMITIVES:
                typ = self.resolve_struct(typ, scope)
            name = t.next()
            if not re.match(r"^[A-Za-z_][A-Za-z0-9_]*$", name):
                raise t.error(f"bad member name '{name}'")
            dims = []
            while t.peek() == "[":
                t.next()
                start = t.i
                depth = 0
                while not (t.peek() == "]" and depth == 0):
                    tok = t.next()
                    depth += tok == "["
                    depth -= tok == "]"
                toks = [tok for tok, _ in t.toks[start:t.i]]
                t.expect("]")
                dims.append(self.dimension(toks, scope))
            t.expect(";")
            if name in seen:
                raise t.error(f"member {name} declared twice")
            seen.add(name)
            s.members.append((name, typ, dims))
        t.expect("}")
        t.expect(";")
        for name, typ, dims in s.members:
            if len(dims) > 1:
                for value, text, _ in dims:
                    if self.top_level_operator(text):
                        raise IdlError(
                            f"{self.path}:{line}: {s.name}.{name}: write the dimension '{text}' "
                            f"as ({text}): fastddsgen 2.3.0 multiplies the dimensions of a "
                            "multi-dimensional array without parentheses")
            if typ not in PRIMITIVES and dims:
                raise IdlError(f"{self.path}:{line}: {s.name}.{name}: arrays of structs are "
                               "not supported")
        key = s.cpp
        self.structs[key] = s
        self.order.append(key)

    def resolve_struct(self, typ, scope):
        name = typ.lstrip(":")
        for k in range(len(scope), -1, -1):
            cand = "::".join(scope[:k] + [name])
            if cand in self.structs:
                return cand
        raise self.t.error(f"type '{typ}' is not supported (primitives, arrays and structs "
                           "declared before use)")

    # --- constant expressions ----------------------------------------------------------------
    def lookup(self, name, scope, need_scoped):
        if name.startswith("::"):
            name = name[2:]
        if need_scoped and "::" not in name:
            raise self.t.error(
                f"array bound '{name}': write the constant with its scope (e.g. "
                f"{'::'.join(scope + [name])}); fastddsgen 2.3.0 copies the bound into "
                "definitions outside the namespace")
        for k in range(len(scope), -1, -1):
            cand = "::".join(scope[:k] + [name])
            if cand in self.consts:
                return cand, self.consts[cand]
        raise self.t.error(f"unknown constant '{name}'")

    def eval_int(self, toks, scope, need_scoped=False):
        py = []
        for tok in toks:
            if re.match(r"^[0-9]+$", tok):
                py.append(tok)
            elif re.match(r"^0[xX]", tok):
                py.append(str(int(tok, 16)))
            elif tok in ("+", "-", "*", "(", ")", "%", "<<", ">>", "|", "&", "^", "~"):
                py.append(tok)
            elif tok == "/":
                py.append("//")
            elif re.match(r"^(::)?[A-Za-z_]", tok):
                _, v = self.lookup(tok, scope, need_scoped)
                if not isinstance(v, int):
                    raise self.t.error(f"constant '{tok}' is not an integer")
                py.append(str(v))
            else:
                raise self.t.error(f"'{tok}' is not allowed in a constant expression")
        try:
            return int(eval(" ".join(py), {"__builtins__": {}}, {}))  # digits and operators only
        except Exception as e:  # noqa: BLE001 - any malformed expression is the IDL's error
            raise self.t.error(f"cannot evaluate '{' '.join(toks)}': {e}") from None

    def dimension(self, toks, scope):
        if not toks:
            raise self.t.error("empty array bound")
        value = self.eval_int(toks, scope, need_scoped=True)
        if value <= 0:
            raise self.t.error(f"array bound {' '.join(toks)} = {value} <= 0")
        bound = None
        if len(toks) == 1 and not re.match(r"^[0-9]", toks[0]):
            bound, _ = self.lookup(toks[0], scope, True)
        return value, " ".join(toks), bound

    @staticmethod
    def top_level_operator(text):
        depth = 0
        for ch in text:
            depth += ch == "("
            depth -= ch == ")"
            if depth == 0 and ch in "+-*/%<>|&^":
                return True
        return False

    def names_of(self, bound):
        if bound is None:
            return None
        v = self.consts.get(bound + "Names")
        if v is None:
            return None
        if not isinstance(v, str):
            raise IdlError(f"{self.path}: {bound}Names must be a string constant")
        names = [n.strip() for n in v.split(",")]
        if len(names) != self.consts[bound] or not all(names):
            raise IdlError(f"{self.path}: {bound}Names has {len(names)} names, {bound} = "
                           f"{self.consts[bound]}")
        return names

    # --- columns -----------------------------------------------------------------------------
    def groups(self, key, path="m"):
        """[(accessor, primitive, array bounds, column names, bytes of a char array or 1)]."""
        out = []
        for name, typ, dims in self.structs[key].members:
            acc = f"{path}.{name}()"
            if typ not in PRIMITIVES:
                out += self.groups(typ, acc)
            elif typ == "char" and len(dims) == 1:
                out.append((acc, "kChars", [], [name], dims[0][0]))
            elif not dims:
                out.append((acc, PRIMITIVES[typ][0], [], [name], 1))
            else:
                labels = [self.names_of(b) or [str(i) for i in range(v)] for v, _, b in dims]
                if len(dims) == 1 and self.names_of(dims[0][2]) is not None:
                    names = labels[0]
                else:
                    names = [name]
                    for lab in labels:
                        names = [f"{n}_{x}" for n in names for x in lab]
                out.append((acc, PRIMITIVES[typ][0], [v for v, _, _ in dims], names, 1))
        return out

    def columns(self, key):
        """[(column name, primitive, count)]."""
        return [(n, prim, count) for _, prim, _, names, count in self.groups(key) for n in names]

    def max_cdr_size(self, key, align=0):
        """Maximum CDR size of the struct from offset `align` (after the encapsulation)."""
        pos = align
        for _, typ, dims in self.structs[key].members:
            n = 1
            for v, _, _ in dims:
                n *= v
            if typ in PRIMITIVES:
                size = PRIMITIVES[typ][1]
                pos += (-pos) % size + size * n
            else:
                pos = self.max_cdr_size(typ, pos)
        return pos
