#!/usr/bin/python3
"""Checks that docs/api.md documents every part of the pmf.v1 gRPC API.

Usage: check_api_docs.py PROTO_DIR DOC_FILE   (e.g. proto docs/api.md)

The .proto files are the contract and docs/api.md is how a robot's
programmer reads it; a field added to a proto without a line in the doc is an
undocumented part of the API, and a row left in the doc after a field went
away describes something that no longer exists. This script compiles every
PROTO_DIR/pmf/v1/*.proto with protoc (`--include_imports
--descriptor_set_out`), reads the FileDescriptorSet with google.protobuf
(Debian's /usr/bin/python3 has it) and compares the pmf.v1 package with the
doc. It checks:

- every service has a `## Service pmf.v1.<Name>` section and every method a
  `### rpc <Method>` heading inside that section;
- every message (nested ones as `Outer.Inner`; map entries excluded) has a
  `### message <Name>` section with a `| field | type | meaning |` table and
  one row per field (oneof members included), the first cell being the field
  name in backticks;
- every enum (nested ones as `Outer.Inner`) has an `### enum <Name>` section
  with a `| value | meaning |` table and one row per value;
- nothing the doc lists is absent from the proto (stale services, rpcs,
  messages, fields, enums, values), sits in the wrong section or is listed
  twice.

Messages go under `## Messages`, enums under `## Enums`; fenced code blocks
are skipped. Every problem is printed on its own line, then
`api docs: N checked, M missing`: N counts the proto items checked (services,
methods, messages, fields, enums, values), M every problem printed (missing,
stale, misplaced, duplicate, no table). Exit status 1 when M > 0, 0 when the
doc is complete, 2 when the protos cannot be compiled. protoc is $PROTOC, else
`protoc` on PATH.
"""

import os
import re
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from google.protobuf import descriptor_pb2

PACKAGE = "pmf.v1"

HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
SERVICE_HEADING = re.compile(r"^Service\s+(\S+)$")
ITEM_HEADING = re.compile(r"^(rpc|message|enum)\s+([A-Za-z_][\w.]*)$")
NAME_CELL = re.compile(r"^`([A-Za-z_][\w.]*)`$")
MESSAGE_HEADER = ["field", "type", "meaning"]
ENUM_HEADER = ["value", "meaning"]


# ---------------------------------------------------------------- the proto


@dataclass
class Api:
    services: dict = field(default_factory=dict)  # "pmf.v1.Name" -> [method]
    messages: dict = field(default_factory=dict)  # "Outer.Inner" -> [field]
    enums: dict = field(default_factory=dict)  # "Outer.Inner" -> [value]


def compile_protos(proto_dir: Path) -> descriptor_pb2.FileDescriptorSet:
    sources = sorted(p.relative_to(proto_dir).as_posix()
                     for p in (proto_dir / "pmf" / "v1").glob("*.proto"))
    if not sources:
        raise RuntimeError(f"no .proto files in {proto_dir / 'pmf' / 'v1'}")
    protoc = os.environ.get("PROTOC", "protoc")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "api.desc"
        run = subprocess.run(
            [protoc, "--include_imports", f"--descriptor_set_out={out}",
             f"-I{proto_dir}", *sources],
            capture_output=True, text=True)
        if run.returncode != 0:
            raise RuntimeError(f"{protoc} failed:\n{run.stderr.strip()}")
        files = descriptor_pb2.FileDescriptorSet()
        files.ParseFromString(out.read_bytes())
    return files


def add_message(api: Api, message, prefix: str) -> None:
    if message.options.map_entry:
        return  # synthetic `map<K, V>` entry: documented as the map field
    name = prefix + message.name
    api.messages[name] = [f.name for f in message.field]
    for nested in message.nested_type:
        add_message(api, nested, name + ".")
    for enum in message.enum_type:
        api.enums[name + "." + enum.name] = [v.name for v in enum.value]


def api_of(files: descriptor_pb2.FileDescriptorSet) -> Api:
    api = Api()
    for file in files.file:
        if file.package != PACKAGE:
            continue  # imports such as google/protobuf/timestamp.proto
        for service in file.service:
            api.services[f"{PACKAGE}.{service.name}"] = [m.name for m in service.method]
        for message in file.message_type:
            add_message(api, message, "")
        for enum in file.enum_type:
            api.enums[enum.name] = [v.name for v in enum.value]
    return api


# ------------------------------------------------------------------ the doc


@dataclass
class Section:
    """One `### message|enum` heading and the table rows under it."""
    line: int
    rows: list = field(default_factory=list)  # (name, line)
    header: list = None  # cells of the table's first row, lower-cased


@dataclass
class Doc:
    services: dict = field(default_factory=dict)  # name -> (line, {method: line})
    messages: dict = field(default_factory=dict)  # name -> Section
    enums: dict = field(default_factory=dict)  # name -> Section
    problems: list = field(default_factory=list)


def cells(line: str) -> list:
    parts = line.strip().strip("|").split("|")
    return [p.strip() for p in parts]


def parse_doc(path: Path) -> Doc:
    doc = Doc()

    def where(number: int) -> str:
        return f"{path}:{number}"

    area = None  # "service", "messages", "enums" or None
    service = None  # current "## Service" name
    section = None  # current Section, rows go there
    in_fence = False
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if line.lstrip().startswith(("```", "~~~")):
            in_fence = not in_fence
            continue
        if in_fence:
            continue
        heading = HEADING.match(line)
        if heading:
            level, text = len(heading.group(1)), heading.group(2)
            if level <= 2:
                section, service = None, None
                area = None
                found = SERVICE_HEADING.match(text) if level == 2 else None
                if found:
                    area, service = "service", found.group(1)
                    if service in doc.services:
                        doc.problems.append(f"{where(number)}: duplicate: ## Service {service}")
                    else:
                        doc.services[service] = (number, {})
                elif level == 2 and text == "Messages":
                    area = "messages"
                elif level == 2 and text == "Enums":
                    area = "enums"
                continue
            if level > 3:
                continue  # sub-headings inside an entry
            section = None
            item = ITEM_HEADING.match(text)
            if not item:
                continue  # prose heading
            kind, name = item.groups()
            expected = {"rpc": "service", "message": "messages", "enum": "enums"}[kind]
            if area != expected:
                place = {"service": "a '## Service' section", "messages": "'## Messages'",
                         "enums": "'## Enums'"}[expected]
                doc.problems.append(f"{where(number)}: misplaced: '### {kind} {name}' "
                                    f"is not under {place}")
                continue
            if kind == "rpc":
                methods = doc.services[service][1]
                if name in methods:
                    doc.problems.append(f"{where(number)}: duplicate: rpc {service}/{name}")
                methods.setdefault(name, number)
                continue
            table = doc.messages if kind == "message" else doc.enums
            if name in table:
                doc.problems.append(f"{where(number)}: duplicate: {kind} {name}")
                section = None  # rows of the repeat are not counted twice
                continue
            section = table[name] = Section(line=number)
            continue
        if section is None or not line.lstrip().startswith("|"):
            continue
        row = cells(line)
        if section.header is None:
            section.header = [c.lower() for c in row]
            continue
        name = NAME_CELL.match(row[0]) if row else None
        if name:
            section.rows.append((name.group(1), number))
    return doc


# ------------------------------------------------------------------ compare


def compare_services(api: Api, doc: Doc, path: Path, problems: list) -> int:
    checked = 0
    for service, methods in api.services.items():
        checked += 1 + len(methods)
        if service not in doc.services:
            problems.append(f"missing: service {service} (no '## Service {service}' section)")
            documented = {}
        else:
            documented = doc.services[service][1]
        for method in methods:
            if method not in documented:
                problems.append(f"missing: rpc {service}/{method} "
                                f"(no '### rpc {method}' under '## Service {service}')")
    for service, (line, documented) in doc.services.items():
        if service not in api.services:
            problems.append(f"{path}:{line}: stale: service {service} is not in the proto")
            continue
        for method, method_line in documented.items():
            if method not in api.services[service]:
                problems.append(f"{path}:{method_line}: stale: rpc {service}/{method} "
                                "is not in the proto")
    return checked


def compare_tables(kind: str, member: str, header: list, expected: dict, documented: dict,
                   path: Path, problems: list) -> int:
    checked = 0
    for name, members in expected.items():
        checked += 1 + len(members)
        section = documented.get(name)
        if section is None:
            problems.append(f"missing: {kind} {name} (no '### {kind} {name}' section)")
            continue
        if section.header != header:
            problems.append(f"{path}:{section.line}: no table: {kind} {name} needs a "
                            f"'| {' | '.join(header)} |' table")
        listed = {}
        for row_name, line in section.rows:
            if row_name in listed:
                problems.append(f"{path}:{line}: duplicate: {kind} {name} {member} {row_name}")
            listed.setdefault(row_name, line)
        for wanted in members:
            if wanted not in listed:
                problems.append(f"{path}:{section.line}: missing: {kind} {name} "
                                f"{member} {wanted}")
        for row_name, line in listed.items():
            if row_name not in members:
                problems.append(f"{path}:{line}: stale: {kind} {name} {member} {row_name} "
                                "is not in the proto")
    for name, section in documented.items():
        if name not in expected:
            problems.append(f"{path}:{section.line}: stale: {kind} {name} is not in the proto")
    return checked


def main(argv: list) -> int:
    if len(argv) != 3:
        print(__doc__.splitlines()[2], file=sys.stderr)
        return 2
    proto_dir, doc_path = Path(argv[1]), Path(argv[2])
    try:
        api = api_of(compile_protos(proto_dir))
    except (OSError, RuntimeError) as error:
        print(f"check_api_docs: {error}", file=sys.stderr)
        return 2
    doc = parse_doc(doc_path)
    problems = list(doc.problems)
    checked = compare_services(api, doc, doc_path, problems)
    checked += compare_tables("message", "field", MESSAGE_HEADER, api.messages, doc.messages,
                              doc_path, problems)
    checked += compare_tables("enum", "value", ENUM_HEADER, api.enums, doc.enums,
                              doc_path, problems)
    for problem in problems:
        print(problem)
    print(f"api docs: {checked} checked, {len(problems)} missing")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
