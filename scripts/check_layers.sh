#!/usr/bin/env bash
# check_layers.sh [SOURCE_DIR [OBJECTS]]: no #include, and with OBJECTS no call, points up a
# layer.
#
# The library is built in layers (CMakeLists.txt, cmake/layers.cmake), each over the ones
# below it only:
#
#   core < ode < model < {det, pi, mc, nd} < case < sweep < io < plot < cli
#
# det, pi, mc and nd are peers: none of them includes another. A file of src/<dir>/ (or of a
# folder below it, src/pi/<folder>/) belongs to <dir>'s layer; a public header
# include/gearpi/<name>.h to the layer of the table HEADER_LAYER below. Every
# `#include "..."` of a file under src/ or include/gearpi/ must name a header of its own
# layer or of a lower one; each one that does not is reported as file:line and the check
# fails. An include without a folder ("foo.h") is of the file's own folder.
#
# OBJECTS is a file that lists the library's object files, one a line (the build writes
# it: BUILD/layer_objects.txt). Then the same holds for the calls: an object file of
# src/<dir>/ that uses a gp_ symbol defined by an object of a higher (or peer) layer is
# reported with the symbol and where it is defined: the libraries of CMakeLists.txt
# (gp_numerics, gp_io, gp_plot) could then not be linked in their order.
#
# KNOWN and KNOWN_CALLS below are the allow-lists of violations already known and being fixed elsewhere:
# they are reported but do not fail the check; an allow-listed one that is no longer
# present fails it, so that the list stays current.
set -u
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root" || exit 2

# --- the layers, lowest first; peers share a rank ---
declare -A RANK=([core]=0 [ode]=1 [model]=2 [nd]=3 [det]=4 [pi]=4 [mc]=4 [case]=5 [sweep]=6
  [io]=7 [plot]=8 [cli]=9)

# --- the public headers' layers ---
declare -A HEADER_LAYER=(
  [error]=core [progress]=core [result]=core [compare]=core [quadrature]=core
  [export]=core [run]=core [case_key]=core [nd_result]=core [units]=core
  [ode]=ode
  [model]=model [physical]=model [fit]=model [reliability]=model
  [det]=det [lyapunov]=det [det_nd]=det
  [nd]=nd [nd_run]=nd [nd_reliability]=nd [nd_split]=nd [nd_ou]=nd [nd_train]=nd
  [grid]=pi [pi]=pi [steady]=pi [nd_steady]=pi
  [mc]=mc [mc_nd]=mc
  [case]=case
  [sweep]=sweep [bifurcation]=sweep
  [h5]=io [nd_h5]=io [csv]=io [checkpoint]=io [case_io]=io [case_file]=io [sweep_case]=io
  [plot]=plot [nd_plot]=plot
)

# --- allow-lists (empty them once the violations are fixed) ---
# includes: "file:included-header"
KNOWN=(
)
# calls: "layer:symbol"
KNOWN_CALLS=(
)

# The layer of a public header, in REPLY: the table, else a src/ folder or a src/ file of
# its name, else "?".
header_layer() {
  local name=$1 hit
  REPLY=${HEADER_LAYER[$name]:-}
  [ -n "$REPLY" ] && return
  if [ -n "${RANK[$name]:-}" ]; then REPLY=$name; return; fi
  hit=$(find src -name "$name.c" 2>/dev/null | head -1)
  REPLY="?"
  if [ -n "$hit" ]; then hit=${hit#src/}; REPLY=${hit%%/*}; fi
  HEADER_LAYER[$name]=$REPLY
}

fails=0
known_seen=()
unmapped=()
report() { # report FILE LINE HEADER FROM TO
  local key="$1:$3" k
  for k in "${KNOWN[@]}"; do
    if [ "$k" = "$key" ]; then
      echo "known (allow-listed): $1:$2: $4 includes $3 ($5)"
      known_seen+=("$key")
      return
    fi
  done
  echo "layer violation: $1:$2: $4 includes $3 ($5)"
  fails=$((fails + 1))
}

files=$(find src include/gearpi -name '*.[ch]' | sort)
declare -A layer_of
for f in $files; do
  case $f in
    include/gearpi/*) b=${f##*/}; header_layer "${b%.h}"; from=$REPLY ;;
    src/*) from=${f#src/}; from=${from%%/*} ;;
  esac
  if [ -z "${RANK[$from]:-}" ]; then
    unmapped+=("$f (layer '$from')")
    continue
  fi
  layer_of[$f]=$from
done

# every quoted include of every file: FILE:LINE:TEXT
while IFS=: read -r f line inc; do
  from=${layer_of[$f]:-}
  [ -n "$from" ] || continue
  inc=${inc#*\"}
  inc=${inc%%\"*}
  case $inc in
    */*) ;;
    *) continue ;; # the file's own folder
  esac
  top=${inc%%/*}
  if [ "$top" = gearpi ]; then
    b=${inc#gearpi/}
    header_layer "${b%.h}"
    to=$REPLY
  else
    to=$top
  fi
  if [ -z "${RANK[$to]:-}" ]; then
    unmapped+=("$inc, included by $f:$line")
    continue
  fi
  if [ "$to" != "$from" ] && [ "${RANK[$to]}" -ge "${RANK[$from]}" ]; then
    if [ "${RANK[$to]}" -eq "${RANK[$from]}" ]; then
      report "$f" "$line" "$inc" "$from" "a peer layer: $to"
    else
      report "$f" "$line" "$inc" "$from" "a higher layer: $to"
    fi
  fi
done < <(grep -n '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' $files)

for u in "${unmapped[@]}"; do
  echo "no layer for $u: add it to RANK or HEADER_LAYER in scripts/check_layers.sh"
  fails=$((fails + 1))
done
for k in "${KNOWN[@]}"; do
  seen=0
  for s in "${known_seen[@]}"; do [ "$s" = "$k" ] && seen=1; done
  if [ $seen -eq 0 ]; then
    echo "allow-listed violation $k is gone: remove it from KNOWN in scripts/check_layers.sh"
    fails=$((fails + 1))
  fi
done

# --- calls, from the object files of a build ---
n_objects=0
list=${2:-}
build=$list
if [ -n "$list" ]; then
  objects=$(sort -u "$list")
  [ -n "$objects" ] || { echo "no object files listed in $list"; exit 2; }
  n_objects=$(echo "$objects" | wc -l)
  rank_list=$(for k in "${!RANK[@]}"; do echo "$k=${RANK[$k]}"; done)
  known_list=$(printf '%s\n' "${KNOWN_CALLS[@]}")
  # nm -A: "OBJECT:VALUE TYPE NAME" or "OBJECT: U NAME"; an object's layer is its src/<dir>
  # shellcheck disable=SC2086
  calls=$(nm -A $objects | awk -v ranks="$rank_list" -v known="$known_list" '
    BEGIN { n = split(ranks, r, "\n"); for (i = 1; i <= n; i++) { split(r[i], kv, "="); rank[kv[1]] = kv[2] }
            n = split(known, k, "\n"); for (i = 1; i <= n; i++) if (k[i] != "") allowed[k[i]] = 1 }
    {
      obj = $0; sub(/:.*/, "", obj); name = $NF; type = $(NF - 1)
      if (name !~ /^gp_/) next
      src = obj; sub(/.*\.dir\/src\//, "src/", src); sub(/\.o$/, "", src)
      layer = src; sub(/^src\//, "", layer); sub(/\/.*/, "", layer)
      if (type == "U") { nu++; ulayer[nu] = layer; usrc[nu] = src; uname[nu] = name }
      else if (type ~ /^[TDBRC]$/) { def[name] = layer; defsrc[name] = src }
    }
    END {
      for (i = 1; i <= nu; i++) {
        name = uname[i]; from = ulayer[i]
        if (!(name in def)) continue           # defined outside the library (or unused)
        to = def[name]
        if (to == from || rank[to] < rank[from]) continue
        what = rank[to] == rank[from] ? "a peer layer" : "a higher layer"
        key = from ":" name
        if (key in allowed) { print "known (allow-listed): " usrc[i] ": calls " name " of " what ": " to " (" defsrc[name] ")"; seen[key] = 1 }
        else print "call violation: " usrc[i] ": calls " name " of " what ": " to " (" defsrc[name] ")"
      }
      for (key in allowed) if (!(key in seen)) print "allow-listed call " key " is gone: remove it from KNOWN_CALLS in scripts/check_layers.sh"
    }')
  if [ -n "$calls" ]; then
    calls=$(echo "$calls" | sort -u)
    echo "$calls"
    fails=$((fails + $(echo "$calls" | grep -vc '^known (allow-listed)')))
  fi
fi

n=$(echo "$files" | wc -l)
if [ $fails -gt 0 ]; then
  echo "check_layers: $fails problem(s) in $n files${build:+ and their objects}"
  exit 1
fi
calls=${build:+, $n_objects objects}
echo "check_layers: $n files$calls: every include${build:+ and call} at its own layer or below (${#known_seen[@]} includes and ${#KNOWN_CALLS[@]} calls allow-listed)"
