"""The man page against the program's own help.

    check_man_page.py QUADSIM MAN_PAGE

Every subcommand `QUADSIM --help` lists must have a section (.SS) in the man
page, and in it the options that `QUADSIM COMMAND --help` prints must be the
options the section documents as items (.TP), no more and no fewer. A section
for a subcommand this binary does not have (one that a later build adds) is
left alone. -h/--help is documented once, for every command.
"""

import re
import subprocess
import sys

OPTION = re.compile(r"(?<![\w-])(--?[a-z][a-z-]*)")


def help_text(quadsim, *words):
    return subprocess.run([quadsim, *words, "--help"], check=True, capture_output=True,
                          text=True).stdout


def help_section(text, title):
    """The lines of the `title:` section of CLI11's help."""
    lines, inside = [], False
    for line in text.splitlines():
        if not line.startswith(" "):
            inside = line.rstrip() == title + ":"
        elif inside:
            lines.append(line)
    return lines


def help_subcommands(text):
    return [line.split()[0] for line in help_section(text, "Subcommands")]


def help_options(text):
    options = set()
    for line in help_section(text, "Options"):
        stripped = line.strip()
        if stripped.startswith("-"):
            # "-o,--output TEXT  ...": the names before the first space.
            options.update(stripped.split()[0].split(","))
    return options - {"-h", "--help"}


def man_sections(page):
    """{subcommand: set of the options its .TP items name}."""
    sections, current, item_next = {}, None, False
    for line in page.replace("\\-", "-").splitlines():
        if line.startswith(".SS "):
            current = line.split()[1]
            sections[current] = set()
        elif line.startswith(".SH "):
            current = None
        elif current and item_next:
            sections[current].update(OPTION.findall(line))
        item_next = line.startswith(".TP")
    return sections


def main(quadsim, man_page):
    with open(man_page, encoding="utf-8") as f:
        sections = man_sections(f.read())
    failures = []
    subcommands = help_subcommands(help_text(quadsim))
    if not subcommands:
        failures.append(f"{quadsim} --help lists no subcommands")
    for command in subcommands:
        if command not in sections:
            failures.append(f"subcommand {command}: no .SS section in {man_page}")
            continue
        printed = help_options(help_text(quadsim, command))
        for option in sorted(printed - sections[command]):
            failures.append(f"{command} {option}: in --help, not an item of the man page")
        for option in sorted(sections[command] - printed):
            failures.append(f"{command} {option}: an item of the man page, not in --help")
    for failure in failures:
        print(f"check_man_page: {failure}", file=sys.stderr)
    print(f"check_man_page: {len(subcommands)} subcommands, {len(failures)} differences")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
