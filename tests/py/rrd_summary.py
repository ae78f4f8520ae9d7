"""Summarise a Rerun .rrd recording as JSON, read with the Python rerun-sdk (0.36.3).

Usage: python rrd_summary.py FILE.rrd [--values ENTITY ...]

Prints one JSON object:
  recordings: number of recording stores in the file
  application_id: of the first recording
  rows: {entity: {component: [[frame, step, stamp, instances], ...]}} for every non-null
        cell of every component (the instance count of a cell is its list length; stamp is
        null when the row has no `stamp` timeline), sorted by (frame, step)
  values: {entity: {component: [[frame, step, value], ...]}} with the full values, only
        for the entities named after --values

Reads the raw chunks with rerun.experimental.RrdReader, so it needs neither a server nor
datafusion; this is an independent reader of what the Rust SDK wrote.
"""

import argparse
import json
import sys

import rerun.experimental as rx

TIMELINES = ("frame", "step", "stamp")
SKIP = ("rerun.controls.RowId", "log_time", "log_tick")


def column_index(batch, name):
    try:
        return batch.schema.names.index(name)
    except ValueError:
        return None


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("rrd")
    parser.add_argument("--values", nargs="*", default=[])
    args = parser.parse_args()
    wanted = {("/" + v.lstrip("/")) for v in args.values}

    reader = rx.RrdReader(args.rrd)
    stores = reader.recordings()
    rows, values = {}, {}
    for chunk in reader.stream():
        if chunk.is_static:
            continue
        entity = chunk.entity_path
        batch = chunk.to_record_batch()
        times = {}
        for t in TIMELINES:
            i = column_index(batch, t)
            times[t] = batch.column(i).cast("int64").to_pylist() if i is not None else None
        for name in batch.schema.names:
            if name in SKIP or name in TIMELINES:
                continue
            col = batch.column(column_index(batch, name))
            for r in range(batch.num_rows):
                if not col[r].is_valid:
                    continue
                cell = col[r].values
                key = [times[t][r] if times[t] is not None else None for t in TIMELINES]
                rows.setdefault(entity, {}).setdefault(name, []).append(key + [len(cell)])
                if entity in wanted:
                    values.setdefault(entity, {}).setdefault(name, []).append(
                        key[:2] + [cell.to_pylist()]
                    )
    for table in (rows, values):
        for comps in table.values():
            for cells in comps.values():
                cells.sort(key=lambda c: (c[0], c[1]))
    json.dump(
        {
            "recordings": len(stores),
            "application_id": stores[0].application_id if stores else None,
            "rows": rows,
            "values": values,
        },
        sys.stdout,
    )


if __name__ == "__main__":
    main()
