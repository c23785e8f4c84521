"""A SPIR-V module read into types, constants, variables and functions of blocks.

This is the structured IR the code generator walks: every id's type,
every constant's value, names (``OpName``) and decorations, and each
function as a list of basic blocks with their merge instructions, which is
all SPIR-V's structured control flow needs.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

from .spirv import Instruction, decode, grammar

# storage classes (SPIR-V spec 3.7)
UNIFORM_CONSTANT, INPUT, UNIFORM, OUTPUT, WORKGROUP, CROSS_WORKGROUP, PRIVATE, FUNCTION = range(8)


class Unsupported(ValueError):
    """A construct softgl's compiler does not translate (yet): named, with its line."""


@dataclass(frozen=True)
class Type:
    kind: str                    # void bool int uint float vector matrix array struct pointer
    elem: "Type | None" = None   # function image sampled_image sampler
    count: int = 0               # vector size, matrix columns, array length
    members: tuple = ()
    storage: int = -1
    dim: int = -1                # image dimensionality (1 = 2D, 3 = Cube)
    name: str = ""
    member_names: tuple = ()

    # -- flattening: every value is a list of scalars in this order
    def flat(self) -> list:
        """The scalar kinds ('float', 'int', 'uint', 'bool') of the flattened value."""
        if self.kind in ("bool", "int", "uint", "float"):
            return [self.kind]
        if self.kind in ("vector", "matrix", "array"):
            return self.elem.flat() * self.count
        if self.kind == "struct":
            out = []
            for m in self.members:
                out += m.flat()
            return out
        if self.kind in ("image", "sampled_image", "sampler"):
            return []
        raise Unsupported(f"values of type {self.kind}")

    @property
    def size(self) -> int:
        return len(self.flat())

    def glsl(self) -> str:
        if self.kind in ("bool", "int", "uint", "float"):
            return self.kind
        if self.kind == "vector":
            p = {"float": "", "int": "i", "uint": "u", "bool": "b"}[self.elem.kind]
            return f"{p}vec{self.count}"
        if self.kind == "matrix":
            c, r = self.count, self.elem.count
            return f"mat{c}" if c == r else f"mat{c}x{r}"
        if self.kind == "array":
            return f"{self.elem.glsl()}[{self.count}]"
        if self.kind == "struct":
            return self.name or "struct"
        if self.kind == "sampled_image":
            return "samplerCube" if self.elem.dim == 3 else "sampler2D"
        return self.kind


def is_int_class(kind):
    return kind in ("int", "uint", "bool")


@dataclass
class Block:
    label: int
    body: list = field(default_factory=list)       # instructions between the label and the end
    merge: Instruction | None = None               # OpSelectionMerge / OpLoopMerge
    terminator: Instruction | None = None

    @property
    def phis(self):
        return [i for i in self.body if i.op == "OpPhi"]


@dataclass
class Function:
    id: int
    name: str
    result_type: Type
    params: list = field(default_factory=list)     # (id, Type)
    blocks: dict = field(default_factory=dict)     # label -> Block, in order
    variables: list = field(default_factory=list)  # OpVariable instructions (Function storage)
    line: int | None = None

    @property
    def entry(self):
        return next(iter(self.blocks))


@dataclass
class Module:
    types: dict = field(default_factory=dict)          # id -> Type
    constants: dict = field(default_factory=dict)      # id -> (Type, [python values])
    globals: dict = field(default_factory=dict)        # id -> (Type pointee, storage, init id)
    names: dict = field(default_factory=dict)          # id -> OpName
    member_names: dict = field(default_factory=dict)   # (struct id, index) -> name
    decorations: dict = field(default_factory=dict)    # id -> {decoration: [literals]}
    functions: dict = field(default_factory=dict)      # id -> Function
    entry: int | None = None
    model: int = 4                  # the entry point's ExecutionModel (4: Fragment)
    ext_glsl: int | None = None
    value_types: dict = field(default_factory=dict)    # result id -> Type
    source: str = ""

    def type_of(self, vid) -> Type:
        return self.value_types[vid]


def _float32(word):
    return struct.unpack("<f", struct.pack("<I", word))[0]


def _scalar_value(t: Type, word: int):
    if t.kind == "float":
        return _float32(word)
    if t.kind == "int":
        return word - (1 << 32) if word & 0x80000000 else word
    if t.kind == "uint":
        return word
    if t.kind == "bool":
        return bool(word)
    raise Unsupported(f"constants of type {t.kind}")


_DECORATION_BUILTIN = 11
_DECORATION_LOCATION = 30


def read_module(binary: bytes) -> Module:
    """Build the IR from a SPIR-V binary."""
    g = grammar()
    dec_names = {v: n for v, (n, _) in g.enum_params["Decoration"].items()}
    m = Module()
    fn = None
    block = None
    for ins in decode(binary):
        op = ins.op
        if op == "OpEntryPoint":
            m.entry = ins.operands[1][1]
            m.model = ins.operands[0][1]          # SPIR-V ExecutionModel: 0 vertex, 4 fragment
        elif op == "OpExtInstImport":
            if ins.operands[0][1] == "GLSL.std.450":
                m.ext_glsl = ins.result
        elif op == "OpSource":
            texts = [v for k, v in ins.operands if k == "LiteralString"]
            if texts:
                m.source = texts[-1]
        elif op == "OpName":
            m.names[ins.operands[0][1]] = ins.operands[1][1]
        elif op == "OpMemberName":
            m.member_names[(ins.operands[0][1], ins.operands[1][1])] = ins.operands[2][1]
        elif op == "OpDecorate":
            target, dec = ins.operands[0][1], ins.operands[1][1]
            m.decorations.setdefault(target, {})[dec_names.get(dec, str(dec))] = \
                [v for _, v in ins.operands[2:]]
        elif op.startswith("OpType"):
            m.types[ins.result] = _make_type(m, ins)
        elif op in ("OpConstant", "OpSpecConstant"):
            t = m.types[ins.result_type]
            if t.kind in ("float", "int", "uint") and len(ins.operands) != 1:
                raise Unsupported("64-bit constants")
            m.constants[ins.result] = (t, [_scalar_value(t, ins.operands[0][1])])
            m.value_types[ins.result] = t
        elif op in ("OpConstantTrue", "OpConstantFalse", "OpSpecConstantTrue",
                    "OpSpecConstantFalse"):
            t = m.types[ins.result_type]
            m.constants[ins.result] = (t, [op.endswith("True")])
            m.value_types[ins.result] = t
        elif op in ("OpConstantComposite", "OpSpecConstantComposite"):
            t = m.types[ins.result_type]
            vals = []
            for cid in ins.ids():
                vals += m.constants[cid][1]
            m.constants[ins.result] = (t, vals)
            m.value_types[ins.result] = t
        elif op == "OpConstantNull":
            t = m.types[ins.result_type]
            vals = [0.0 if k == "float" else (False if k == "bool" else 0) for k in t.flat()]
            m.constants[ins.result] = (t, vals)
            m.value_types[ins.result] = t
        elif op == "OpSpecConstantOp":
            raise Unsupported("specialisation constant expressions")
        elif op == "OpVariable" and fn is None:
            ptr = m.types[ins.result_type]
            init = ins.operands[1][1] if len(ins.operands) > 1 else None
            m.globals[ins.result] = (ptr.elem, ptr.storage, init)
            m.value_types[ins.result] = ptr
        elif op == "OpFunction":
            fn = Function(ins.result, m.names.get(ins.result, f"f{ins.result}"),
                          m.types[ins.result_type], line=ins.line)
            m.functions[ins.result] = fn
        elif op == "OpFunctionParameter":
            t = m.types[ins.result_type]
            fn.params.append((ins.result, t))
            m.value_types[ins.result] = t
        elif op == "OpFunctionEnd":
            fn = None
            block = None
        elif op == "OpLabel":
            block = Block(ins.result)
            fn.blocks[ins.result] = block
        elif fn is not None and block is not None:
            if op in ("OpLine", "OpNoLine", "OpUndef") and op != "OpUndef":
                continue
            if op == "OpVariable":
                fn.variables.append(ins)
                m.value_types[ins.result] = m.types[ins.result_type]
                continue
            if op in ("OpSelectionMerge", "OpLoopMerge"):
                block.merge = ins
                continue
            if op in ("OpBranch", "OpBranchConditional", "OpSwitch", "OpReturn",
                      "OpReturnValue", "OpKill", "OpUnreachable", "OpTerminateInvocation"):
                block.terminator = ins
                continue
            if ins.result is not None and ins.result_type is not None:
                m.value_types[ins.result] = m.types[ins.result_type]
            block.body.append(ins)
        elif op == "OpUndef":
            t = m.types[ins.result_type]
            m.constants[ins.result] = (t, [0.0 if k == "float" else (False if k == "bool" else 0)
                                          for k in t.flat()])
            m.value_types[ins.result] = t
    if m.entry is None:
        raise Unsupported("a module without an entry point")
    return m


def _make_type(m: Module, ins: Instruction) -> Type:
    op = ins.op
    lit = ins.literals()
    ids = ins.ids()
    if op == "OpTypeVoid":
        return Type("void")
    if op == "OpTypeBool":
        return Type("bool")
    if op == "OpTypeInt":
        if lit[0] != 32:
            raise Unsupported(f"{lit[0]}-bit integers")
        return Type("int" if lit[1] else "uint")
    if op == "OpTypeFloat":
        if lit[0] != 32:
            raise Unsupported(f"{lit[0]}-bit floats")
        return Type("float")
    if op == "OpTypeVector":
        return Type("vector", m.types[ids[0]], lit[0])
    if op == "OpTypeMatrix":
        return Type("matrix", m.types[ids[0]], lit[0])
    if op == "OpTypeArray":
        length = m.constants[ids[1]][1][0]
        return Type("array", m.types[ids[0]], int(length))
    if op == "OpTypeRuntimeArray":
        raise Unsupported("runtime-sized arrays")
    if op == "OpTypeStruct":
        return Type("struct", members=tuple(m.types[i] for i in ids),
                    name=m.names.get(ins.result, ""),
                    member_names=tuple(m.member_names.get((ins.result, k), f"m{k}")
                                       for k in range(len(ids))))
    if op == "OpTypePointer":
        storage = ins.operands[0][1]
        return Type("pointer", m.types[ids[0]], storage=storage)
    if op == "OpTypeFunction":
        return Type("function", m.types[ids[0]], members=tuple(m.types[i] for i in ids[1:]))
    if op == "OpTypeImage":
        dim = ins.operands[1][1]
        return Type("image", m.types[ids[0]], dim=dim)
    if op == "OpTypeSampledImage":
        return Type("sampled_image", m.types[ids[0]], dim=m.types[ids[0]].dim)
    if op == "OpTypeSampler":
        return Type("sampler")
    raise Unsupported(f"the type {op[6:]}")
