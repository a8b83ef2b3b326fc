#!/usr/bin/env bash
# Make MP4 movies (H.264, yuv420p) from a run's frames, one per camera.
# Usage: scripts/make_movie.sh DIR [FPS]
#   DIR  a run's output folder (frames in DIR/frames) or a folder of frames itself,
#        holding CAM_NNNNNN.png files as written by inletsph ([render] dt > 0, or --render)
#   FPS  frames per second of the movie (default 25)
# Writes DIR/CAM.mp4 for every camera prefix found and prints each file with its frame
# count. Exit status: 0, or non-zero if there are no frames or ffmpeg fails.
set -euo pipefail
dir=${1:?usage: scripts/make_movie.sh DIR [FPS]}
fps=${2:-25}
frames=$dir
[ -d "$dir/frames" ] && frames=$dir/frames
shopt -s nullglob
pngs=("$frames"/*_[0-9][0-9][0-9][0-9][0-9][0-9].png)
if [ ${#pngs[@]} -eq 0 ]; then
    echo "make_movie: no CAM_NNNNNN.png frames in $frames" >&2
    exit 1
fi
cams=$(for f in "${pngs[@]}"; do b=$(basename "$f"); echo "${b%_*}"; done | sort -u)
for cam in $cams; do
    list=("$frames/${cam}"_[0-9][0-9][0-9][0-9][0-9][0-9].png)
    first=$(basename "${list[0]}" .png); first=${first##*_}
    out=$dir/$cam.mp4
    # frames are numbered without gaps from the first (a restart continues the numbering);
    # the pad filter only matters for frames not made by inletsph (libx264 yuv420p needs
    # even sizes, which [render] width/height enforce)
    ffmpeg -loglevel error -y -framerate "$fps" -start_number "$((10#$first))" \
        -i "$frames/${cam}_%06d.png" -vf "pad=ceil(iw/2)*2:ceil(ih/2)*2" \
        -c:v libx264 -pix_fmt yuv420p -movflags +faststart "$out"
    echo "make_movie: $out (${#list[@]} frames at $fps fps)"
done
