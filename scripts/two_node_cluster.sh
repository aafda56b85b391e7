#!/usr/bin/env bash
# Two Ray nodes on one machine (a head of 0 CPUs and a worker node of 1 CPU), a tiny fovgym
# study on them from another shell with --address, then only this instance ended, by pid
# (docs/scaling.md, "Two nodes on one machine"). `ray stop` would end every Ray process of the
# machine, other users' too; here the processes are the ones holding files under TEMP open.
#   scripts/two_node_cluster.sh STUDY_YAML STUDY_DIR [PORT] [TEMP]
set -u
STUDY=${1:?study config}; OUT=${2:?study dir}; PORT=${3:-6391}; TEMP=${4:-/tmp/ray-two-node-$PORT}
mine() {   # pids of processes with a file under $TEMP open (the instance's raylets, GCS, agents, workers)
  for p in $(ps -eo pid=); do ls -l /proc/$p/fd 2>/dev/null | grep -q -- "$TEMP" && echo "$p"; done
}
t0=$(date +%s.%N)
ray start --head --port="$PORT" --num-cpus=0 --temp-dir="$TEMP" --include-dashboard=false --disable-usage-stats >/dev/null
ray start --address="127.0.0.1:$PORT" --num-cpus=1 --disable-usage-stats >/dev/null
echo "two nodes up in $(python3 -c "print(round($(date +%s.%N) - $t0, 1))") s"
bash -c "fovgym study --config '$STUDY' --study-dir '$OUT' --address 127.0.0.1:$PORT --verbose 0"   # another shell
rc=$?
pids=$(mine)
echo "ending this instance's processes: $(echo $pids)"
kill $pids 2>/dev/null; sleep 5
left=$(for p in $pids; do kill -0 "$p" 2>/dev/null && echo "$p"; done)
[ -n "$left" ] && { echo "SIGKILL to what ignored SIGTERM: $(echo $left)"; kill -9 $left 2>/dev/null; }
sleep 1; [ -z "$(mine)" ] && echo "nothing of $TEMP left"
exit $rc
