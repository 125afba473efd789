"""packaging/copyright as Debian's machine-readable format (DEP-5) wants it, and
as this project keeps it: one paragraph a library, with its license text.

    check_copyright.py COPYRIGHT

The header paragraph names the format; every other paragraph is a Files
paragraph with Copyright and License, and its License field carries the
license's text (so that adding or dropping a library is one paragraph, with
no stand-alone License paragraph to keep in step). Lines fit in 80 columns,
and no two paragraphs claim the same Files pattern.
"""

import re
import sys

FORMAT = "https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/"
FIELD = re.compile(r"^([A-Za-z][A-Za-z-]*):(.*)$")


def paragraphs(text):
    """[(first line number, {field: [first line, continuation lines...]})]"""
    result, fields, field, start = [], {}, None, None
    for number, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            if fields:
                result.append((start, fields))
            fields, field = {}, None
            continue
        if line[0] in " \t":
            if field is None:
                raise ValueError(f"line {number}: a continuation line without a field")
            fields[field].append(line)
            continue
        match = FIELD.match(line)
        if not match:
            raise ValueError(f"line {number}: not 'Field: value': {line!r}")
        field = match.group(1)
        if field in fields:
            raise ValueError(f"line {number}: {field} twice in one paragraph")
        if not fields:
            start = number
        fields[field] = [match.group(2).strip()]
    if fields:
        result.append((start, fields))
    return result


def problems(text):
    found = [f"line {n}: {len(line)} columns"
             for n, line in enumerate(text.splitlines(), 1) if len(line) > 80]
    try:
        parsed = paragraphs(text)
    except ValueError as error:
        return found + [str(error)]
    if not parsed or parsed[0][1].get("Format", [""])[0] != FORMAT:
        return found + [f"the first paragraph is not a header with Format: {FORMAT}"]
    patterns = {}
    for start, fields in parsed[1:]:
        where = f"paragraph at line {start}"
        if "Files" not in fields:
            found.append(f"{where}: not a Files paragraph")
            continue
        for field in ("Copyright", "License"):
            if not fields.get(field, [""])[0]:
                found.append(f"{where}: no {field}")
        if len(fields.get("License", [])) < 2:
            found.append(f"{where}: License {fields.get('License', [''])[0]!r} without its text")
        for pattern in " ".join(fields["Files"]).split():
            if pattern in patterns:
                found.append(f"{where}: Files {pattern} also at line {patterns[pattern]}")
            patterns[pattern] = start
    return found


def main(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    found = problems(text)
    for problem in found:
        print(f"check_copyright: {path}: {problem}", file=sys.stderr)
    print(f"check_copyright: {len(found)} problems")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
