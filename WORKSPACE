# Bazel workspace of the lodbake repository, for the example in integrations/bazel/ (see its BUILD.bazel).
# WORKSPACE rather than MODULE.bazel: written for Bazel 4 (Debian's bazel-bootstrap 4.2.3), which has no
# bzlmod. Nothing is downloaded: only native rules and integrations/bazel/lodbake.bzl.
workspace(name = "lodbake")

# The lodbake binary the LOD actions run: Cargo's release build in this checkout
# (`cargo build --release -p lodbake` first). Bazel hashes the file like any source: a binary whose bytes
# change reruns every LOD, a no-op rebuild none. With CARGO_TARGET_DIR elsewhere, or an installed lodbake,
# change `path` to that folder.
new_local_repository(
    name = "lodbake_release",
    path = "target/release",
    build_file_content = 'exports_files(["lodbake"], visibility = ["//visibility:public"])\n',
)
