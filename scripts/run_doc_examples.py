"""Runs every ```python block of a docs page, with the page's example run
directories (`out/NAME/`) replaced by real ones, so that the page's code is
tested code.

Usage: run_doc_examples.py PAGE.md NAME=DIR [NAME=DIR ...]
Prints each block's output; exits 1 on the first block that fails.
"""
import contextlib
import io
import re
import sys
import traceback
import warnings

warnings.filterwarnings("ignore")
page, runs = sys.argv[1], dict(a.split("=", 1) for a in sys.argv[2:])
blocks = re.findall(r"```python\n(.*?)```", open(page).read(), flags=re.S)
if not blocks:
    print(f"{page}: no python blocks")
    sys.exit(1)
for k, block in enumerate(blocks, 1):
    for name, path in runs.items():
        block = block.replace(f'"out/{name}/', f'"{path}/')
    if re.search(r'"out/', block):
        print(f"block {k} reads a run this script was not given:\n{block}")
        sys.exit(1)
    output = io.StringIO()
    try:
        with contextlib.redirect_stdout(output):
            exec(compile(block, f"{page}, block {k}", "exec"), {})
    except Exception:
        print(f"block {k} FAILED:\n{block}\n{traceback.format_exc()}")
        sys.exit(1)
    print(f"ok block {k}:\n{output.getvalue()}")
print(f"all {len(blocks)} blocks ran")
