#!/usr/bin/env bash
# Merges the archives of a sharded sweep into one, once every shard is done: the job that
# jobs/submit.sh makes wait for the array (--dependency=afterany:ARRAY).
#
#   sbatch --dependency=afterany:123 jobs/merge.sbatch MERGED.h5 SHARD_0.h5 SHARD_1.h5 ...
#
# It merges only when no shard has tasks left to run (a shard whose job stopped early, see that
# job's "sphero-job: stopping" line, is named and nothing is merged: exit 1). Failed tasks are
# merged as failed (exit 3, named; run them again in their shard with -retry_failed and merge
# again: the merge replaces MERGED.h5, keeping the previous one as MERGED.h5.prev).
#   SPHERO_ARCHIVE_TOOL  sphero-archive (default build/bin/sphero-archive in the working folder)
#   SPHERO_MERGE_ARGS    extra words for sphero-archive merge (e.g. --accept-other-build)
#SBATCH --job-name=sphero-merge
#SBATCH --ntasks=1
#SBATCH --time=1:00:00
set -uo pipefail

say() { printf 'sphero-job: %s %s\n' "$(date '+%Y-%m-%d %H:%M:%S')" "$*"; }

if [ $# -lt 2 ]; then
  say "stopping: usage: merge.sbatch MERGED.h5 SHARD.h5 [SHARD.h5 ...]"
  exit 1
fi
out=$1
shift
tool=${SPHERO_ARCHIVE_TOOL:-build/bin/sphero-archive}
if [ ! -x "$tool" ]; then
  say "stopping: no program at SPHERO_ARCHIVE_TOOL=$tool (working folder $(pwd))"
  exit 1
fi
say "job ${SLURM_JOB_ID:-(not under SLURM)}: merging ${#} shards into $out"

# The closing line of `sphero-archive show`: "F finished, X failed, R to run; ...".
incomplete=() failed=()
for shard in "$@"; do
  if ! table=$("$tool" show "$shard" 2>&1); then
    say "shard $shard: cannot be read: $table"
    incomplete+=("$shard")
    continue
  fi
  counts=$(printf '%s\n' "$table" | tail -n 1)
  counts=${counts%%;*}
  say "shard $shard: $counts"
  read -r n_finished _ n_failed _ n_left _ <<<"${counts//,/}"
  case "$n_finished$n_failed$n_left" in *[!0-9]*)
    say "shard $shard: unexpected closing line of sphero-archive show: $counts"
    incomplete+=("$shard")
    continue
    ;;
  esac
  [ "$n_left" -eq 0 ] || incomplete+=("$shard")
  if [ "$n_failed" -gt 0 ]; then
    mapfile -t keys < <(printf '%s\n' "$table" | awk '$2 == "failed" { print $1 }')
    failed+=("${keys[@]}")
  fi
done

if [ ${#incomplete[@]} -gt 0 ]; then
  say "stopping: not merged: ${#incomplete[@]} shard(s) not done: ${incomplete[*]} (their jobs stopped early: see their 'sphero-job: stopping' lines); once they are done: $tool merge $out $*"
  exit 1
fi

read -ra extra <<<"${SPHERO_MERGE_ARGS:-}"
"$tool" merge "$out" "$@" "${extra[@]}"
code=$?
if [ "$code" -ne 0 ]; then
  say "stopping: sphero-archive merge ended with $code (its message is above)"
  exit "$code"
fi
say "merged: $out ($("$tool" show "$out" | tail -n 1 | sed 's/;.*//'))"
if [ ${#failed[@]} -gt 0 ]; then
  say "done with failures: ${#failed[@]} task(s) failed: ${failed[*]:0:20}; see '$tool show $out' (messages in /tasks/message); run them again in their shard with -retry_failed, then merge again"
  exit 3
fi
say "done: every task of every shard is in $out"
