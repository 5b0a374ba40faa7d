#!/usr/bin/env bash
# Issue 17's benchmark (benches/README.md, "Batch rendering"): 100 renders of
# the teapot scene (docs/examples/teapot.toml) at 512x512 with 4 samples, a
# turntable of 100 views, timed as
#   loop   a loop of `gloss render` processes, one per view (each on every core);
#   w2t1   `gloss batch` with 2 workers of 1 thread (the default on 2 cores);
#   w1t2   `gloss batch` with 1 worker of 2 threads;
#   ray    `python -m gloss.batch --ray ADDRESS` on a Ray cluster of 2 CPUs
#          started once beforehand (its start-up is timed apart);
# in ROUNDS interleaved rounds, each into an empty folder. Prints wall seconds,
# frames per second and peak resident memory (/usr/bin/time).
# Usage: benches/batch.sh [ROUNDS]   (needs target/release/gloss and .venv)
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${1:-3}
GLOSS=${GLOSS:-$PWD/target/release/gloss}
PY=${PY:-$PWD/.venv/bin/python}
W=$(mktemp -d /tmp/gloss-batch-bench.XXXXXX)
trap 'rm -rf "$W"; "$PWD/.venv/bin/ray" stop --force >/dev/null 2>&1 || true' EXIT
cp docs/examples/teapot.toml "$W/teapot.toml"
job() { # workers threads
    cat >"$W/job-$1-$2.toml" <<JOB
inputs = ["teapot.toml"]
size = "512x512"
samples = 4
workers = $1
threads = $2
[views]
turntable = { frames = 100, elevation = 20 }
JOB
}
job 2 1
job 1 2
peak() { grep "Maximum resident" "$1" | awk '{print $6}'; }
t0=$(date +%s.%N)
RAY_USAGE_STATS_ENABLED=0 .venv/bin/ray start --head --node-ip-address=127.0.0.1 --port=6391 \
    --num-cpus=2 --include-dashboard=false --disable-usage-stats >/dev/null 2>&1
echo "ray start: $(echo "$(date +%s.%N) - $t0" | bc) s"
grep -m1 "model name" /proc/cpuinfo
echo "round kind seconds frames/s peak_MiB"
for r in $(seq "$ROUNDS"); do
    for kind in loop w2t1 w1t2 ray; do
        out="$W/out-$kind-$r"
        s=$(date +%s.%N)
        case $kind in
        loop)
            mkdir -p "$out"
            for k in $(seq 0 99); do
                az=$(echo "360 * $k / 100" | bc -l)
                /usr/bin/time -v -o "$W/time-loop-$k" "$GLOSS" render "$W/teapot.toml" \
                    --size 512x512 --samples 4 --orbit "$az,20" --fit 0.8 --fov 40 \
                    -o "$out/$k.png" >/dev/null
            done
            mem=$(for k in $(seq 0 99); do peak "$W/time-loop-$k"; done | sort -n | tail -1)
            ;;
        w2t1 | w1t2)
            j=$([ $kind = w2t1 ] && echo "$W/job-2-1.toml" || echo "$W/job-1-2.toml")
            /usr/bin/time -v -o "$W/time-$kind" "$GLOSS" batch "$j" -o "$out" >/dev/null
            mem=$(peak "$W/time-$kind")
            ;;
        ray)
            /usr/bin/time -v -o "$W/time-$kind" "$PY" -m gloss.batch "$W/job-2-1.toml" -o "$out" \
                --ray 127.0.0.1:6391 --chunk 4 >/dev/null 2>&1
            mem=$(peak "$W/time-$kind")
            ;;
        esac
        e=$(echo "$(date +%s.%N) - $s" | bc)
        echo "$r $kind $e $(echo "100 / $e" | bc -l | cut -c1-5) $((mem / 1024))"
    done
done
# The Ray workers' memory: the largest resident set among the worker
# processes after the last run (they stay alive between tasks).
ps -eo rss,args | grep -E "ray::(IDLE|_render_task)" | grep -v grep | sort -n | tail -2 |
    awk '{printf "ray worker RSS: %d MiB\n", $1/1024}'
