"""docs/performance.md: the pandas + moocore counterpart of `tiresweep pareto`
on a narrow results table (design_id, f1, f2, f3, status), all minimised.
Usage: python3 benches/pareto_pandas.py DIR/narrow/results.csv
(tables from `cargo run --release --example big_results narrow DIR/narrow 1000000`;
pip install pandas moocore). Time the whole process with /usr/bin/time too.
"""
import sys, time
t0 = time.time()
import pandas as pd, moocore
t1 = time.time()
df = pd.read_csv(sys.argv[1])
ok = df[df.status == "ok"]
front = moocore.is_nondominated(ok[["f1", "f2", "f3"]].to_numpy())
t2 = time.time()
print(f"import {t1-t0:.3f} s, read_csv + is_nondominated {t2-t1:.3f} s, front {front.sum()}")
