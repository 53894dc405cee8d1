#!/usr/bin/env bash
# Checks that every document the code and the docs cite is in the repository:
#   1. no citation of the team's notes outside the repository by their old names ("spec §1.4",
#      "pwclo-net-spec.md", "reference notes §6.2", "../shared/...", a bare "design.md", ...);
#   2. every repository path "docs/....md" named in a tracked file exists;
#   3. every relative Markdown link to a .md file ("[x](spec/network-spec.md)") resolves.
# Usage: scripts/check-doc-citations.sh   (from anywhere in the checkout; exit 1 on a finding)
# Runs over the files git tracks, in well under a second.
set -euo pipefail
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"

self=scripts/check-doc-citations.sh
status=0
fail() { echo "$1" >&2; status=1; }

# 1. Old names. A document name counts as bare when no "/" precedes it (docs/design.md is fine).
old='spec §|spec (preface|appendix)|pwclo-net-spec|reference notes|shared/(docs|tools|data)|'
old+='(^|[^/A-Za-z0-9_.-])(design|kitti-metric|synthetic-lidar|style|synthetic-lidar-notes)\.md'
if hits=$(git grep --untracked -nIE "$old" -- . ":(exclude)$self"); then
  while IFS= read -r h; do
    fail "$h"$'\n'"  ^ cites a document outside the repository (or by a name that is not a path): cite docs/... instead"
  done <<< "$hits"
fi

# 2. docs/....md paths.
while IFS=: read -r file path; do
  [[ -e "$path" ]] || fail "$file: cites $path, which does not exist"
done < <(git grep --untracked -oIE "docs/[A-Za-z0-9_./-]*[A-Za-z0-9_-]\.md" -- . ":(exclude)$self" | sort -u)

# 3. Relative Markdown links to .md files, resolved from the linking file's folder.
while IFS=: read -r file link; do
  target=${link#*](}
  target=${target%)}
  target=${target%%#*}
  [[ "$target" == *://* || "$target" == /* ]] && continue
  [[ -e "$(dirname "$file")/$target" ]] || fail "$file: links to $target, which does not exist"
done < <(git grep --untracked -oIE "\]\([^)# ]+\.md(#[^)]*)?\)" -- '*.md' | sort -u)

if [[ $status -eq 0 ]]; then echo "check-doc-citations: every cited document is in the repository"; fi
exit $status
