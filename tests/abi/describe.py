#!/usr/bin/env python3
"""Describes librmrl_gts's ABI as text, one fact a line, sorted:

    symbol NAME                      every dynamic symbol the library defines (nm -D)
    function PROTOTYPE               every function the header declares, whitespace collapsed
    struct NAME size N align N       every struct the header defines (as the C compiler lays it out)
    field STRUCT.NAME offset N size N
    constant NAME VALUE              every #define but the include guard and the version
    status NAME VALUE                every value of enum RmrlGtsStatus

    python3 tests/abi/describe.py HEADER LIBRARY
"""
import os
import re
import subprocess
import sys
import tempfile


def describe(header_path, library):
    header = open(header_path, encoding="utf-8").read()
    # Comments go first: they hold words like "struct" and semicolons.
    code = re.sub(r"//[^\n]*", "", header)
    code = re.sub(r"/\*.*?\*/", "", code, flags=re.S)
    lines = []
    for name, value in re.findall(r"^#define\s+(RMRL_GTS_\w+)\s+(\S.*)$", code, re.M):
        if name != "RMRL_GTS_H" and not name.startswith("RMRL_GTS_VERSION_"):
            lines.append(f"constant {name} {value.strip()}")
    enum = re.search(r"enum RmrlGtsStatus\s*(?:#if.*?#endif[^\n]*\n)?\s*\{(.*?)\};", code, re.S)
    for name, value in re.findall(r"(RMRL_GTS_\w+)\s*=\s*(-?\d+)", enum.group(1) if enum else ""):
        lines.append(f"status {name} {value}")
    for decl in re.findall(r"^[A-Za-z][^;#{}]*\brmrl_gts_\w+\s*\([^;]*\);", code, re.M):
        lines.append("function " + re.sub(r"\s+", " ", decl).replace("( ", "(").replace(" )", ")"))
    structs = re.findall(r"typedef struct (\w+) \{(.*?)\} \1;", code, re.S)
    program = ["#include <stdio.h>", "#include <stddef.h>", "#include <stdalign.h>", f'#include "{os.path.abspath(header_path)}"', "int main(void) {"]
    for name, body in structs:
        program.append(f'  printf("struct {name} size %zu align %zu\\n", sizeof({name}), alignof({name}));')
        for field in re.findall(r"(\w+)\s*(?:\[[^\]]*\])?\s*;", body):
            program.append(f'  printf("field {name}.{field} offset %zu size %zu\\n", offsetof({name}, {field}), sizeof((({name} *)0)->{field}));')
    program += ["  return 0;", "}"]
    with tempfile.TemporaryDirectory() as tmp:
        source, binary = os.path.join(tmp, "layout.c"), os.path.join(tmp, "layout")
        open(source, "w").write("\n".join(program) + "\n")
        subprocess.run(["cc", "-std=c11", "-Wall", "-Werror", source, "-o", binary], check=True)
        lines += subprocess.run([binary], check=True, capture_output=True, text=True).stdout.splitlines()
    nm = subprocess.run(["nm", "-D", "--defined-only", library], check=True, capture_output=True, text=True).stdout
    lines += [f"symbol {line.split()[-1]}" for line in nm.splitlines() if line.strip()]
    return sorted(set(lines))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__.strip())
    print("\n".join(describe(sys.argv[1], sys.argv[2])))
