#!/usr/bin/env python3
"""Moves a run folder written before timings left epochs.csv to today's layout.

    python3 scripts/migrate-run.py RUN_OR_FOLDER...

Every run folder at or under the given paths (a folder with checkpoint.json
and epochs.csv) whose epochs.csv still holds the timing columns is rewritten:

- epochs.csv keeps epoch, mean_pre, mean_post, accepted, step_fraction, kl,
  each value's text exactly as written;
- timings.csv gets epoch and the six timing columns;
- checkpoint.json's csv_lengths get the new byte lengths of the rows its
  checkpoint covers (rows after it stay in the files and are cut on resume, as
  before), edited in place so that every other byte stays as it was (a
  checkpoint of a trainer from before CSV lengths keeps its text);
- provenance.json, if absent, records epochs 0..checkpoint as one stretch whose
  build, CPU and numerics path are "unrecorded".

Run folders already in the new layout are left alone, so running it twice is
harmless. Nothing else is read or changed.
"""
import json
import os
import re
import sys

KEPT = ["epoch", "mean_pre", "mean_post", "accepted", "step_fraction", "kl"]
TIMING = ["sampling_s", "physics_s", "inner_s", "meta_gradient_s", "cg_s", "line_search_s"]
LENGTHS = re.compile(r'("csv_lengths": \{\s*"training": \d+,)(\s*)"epochs": (\d+)(\s*)\}')


def write_atomic(path, data):
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def migrate(run):
    epochs_path = os.path.join(run, "epochs.csv")
    checkpoint_path = os.path.join(run, "checkpoint.json")
    with open(epochs_path, "rb") as f:
        old = f.read()
    lines = old.split(b"\n")
    header = lines[0].decode().split(",")
    if header == KEPT:
        return False
    if header != KEPT + TIMING:
        raise SystemExit(f"{epochs_path}: unexpected columns {header}")
    with open(checkpoint_path, encoding="utf-8") as f:
        checkpoint_text = f.read()
    match = LENGTHS.search(checkpoint_text)
    if match:
        covered = int(match.group(3))
    elif "csv_lengths" not in json.loads(checkpoint_text):
        # Written by a trainer before CSV lengths (such a run cannot be resumed):
        # every row is the checkpoint's, and checkpoint.json stays as it is.
        covered = len(old)
    else:
        raise SystemExit(f"{checkpoint_path}: csv_lengths of neither layout")
    # Byte ranges of the old file, line by line (the last element after the final newline is empty).
    epochs_out, timings_out = [",".join(KEPT).encode()], [",".join(["epoch"] + TIMING).encode()]
    new_epochs_len = new_timings_len = None
    offset = len(lines[0]) + 1
    if covered == offset:
        new_epochs_len, new_timings_len = len(epochs_out[0]) + 1, len(timings_out[0]) + 1
    for line in lines[1:]:
        end = offset + len(line) + 1
        if line == b"":
            offset = end
            continue
        fields = line.split(b",")
        if len(fields) != len(KEPT) + len(TIMING):
            if end - 1 > covered:  # a torn row after the checkpoint: it goes on resume anyway
                break
            raise SystemExit(f"{epochs_path}: a row with {len(fields)} fields inside the checkpointed part")
        epochs_out.append(b",".join(fields[: len(KEPT)]))
        timings_out.append(b",".join(fields[:1] + fields[len(KEPT):]))
        if end == covered:
            new_epochs_len = sum(len(x) + 1 for x in epochs_out)
            new_timings_len = sum(len(x) + 1 for x in timings_out)
        offset = end
    if new_epochs_len is None:
        raise SystemExit(f"{checkpoint_path}: csv_lengths.epochs = {covered} does not end a row of {epochs_path}")
    epoch = json.loads(checkpoint_text)["epoch"]
    if new_epochs_len != len(b"\n".join(epochs_out[: epoch + 1])) + 1:
        raise SystemExit(f"{checkpoint_path}: its csv_lengths do not cover exactly its {epoch} epochs")
    new_checkpoint = checkpoint_text if not match else LENGTHS.sub(
        lambda m: f'{m.group(1)}{m.group(2)}"epochs": {new_epochs_len},{m.group(2)}"timings": {new_timings_len}{m.group(4)}}}',
        checkpoint_text,
        count=1,
    )
    provenance_path = os.path.join(run, "provenance.json")
    write_atomic(os.path.join(run, "timings.csv"), b"\n".join(timings_out) + b"\n")
    write_atomic(epochs_path, b"\n".join(epochs_out) + b"\n")
    write_atomic(checkpoint_path, new_checkpoint.encode())
    if not os.path.exists(provenance_path):
        unknown = "unrecorded"
        stretch = {
            "from_epoch": 0,
            "to_epoch": epoch,
            "trainer_version": unknown,
            "commit": unknown,
            "numerics": unknown,
            "cpu": unknown,
            "threads": 0,
        }
        write_atomic(provenance_path, json.dumps({"stretches": [stretch] if epoch else []}, indent=2).encode())
    return True


def runs_under(path):
    if os.path.isfile(os.path.join(path, "checkpoint.json")) and os.path.isfile(os.path.join(path, "epochs.csv")):
        yield path
        return
    for root, dirs, files in os.walk(path):
        dirs.sort()
        if "checkpoint.json" in files and "epochs.csv" in files:
            yield root
            dirs.clear()


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if argv else 2
    moved = kept = 0
    for path in argv:
        for run in runs_under(path):
            if migrate(run):
                moved += 1
            else:
                kept += 1
    print(f"migrate-run: {moved} run(s) migrated, {kept} already in the new layout")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
