# Trompe in a container: the service on 0.0.0.0:8080, or batch renders with `trompe render`.
#   buildah bud --storage-driver vfs --isolation chroot --build-arg TROMPE_COMMIT=$(git rev-parse --short=12 HEAD) \
#       -f docker/Dockerfile -t trompe .                           (or: docker build -f docker/Dockerfile -t trompe .)
#   docker run --rm -p 8080:8080 trompe                             (the service)
#   docker run --rm --user "$(id -u):$(id -g)" -v "$PWD:/work" trompe render scene.json -o out/
# Two images: the default (last stage, `full`) and `--target slim`, without the codec module
# (Assimp): mesh files then answer 422 saying so. PNG and JPEG are read by libspng and
# libjpeg-turbo in both.
# Everything comes from Debian 12 packages; nothing is fetched at run time. Mesa's llvmpipe renders
# on the CPU: no GPU or /dev/dri is needed. Sizes and what each dependency costs: docs/deployment.md.
ARG BASE=debian:12

# Build: the project's own scripts, the product only (no tests), stripped.
FROM ${BASE} AS build
ARG TROMPE_COMMIT=
WORKDIR /src
COPY . .
RUN TROMPE_PRODUCT_ONLY=1 BUILD_TYPE=Release TROMPE_COMMIT="${TROMPE_COMMIT}" bash scripts/build.sh \
 && strip --strip-unneeded build/trompe build/libtrompe-codecs.so \
 && build/trompe --version

# What both images run on: EGL with Mesa's llvmpipe, libdeflate and ISA-L (igzip), libspng, libjpeg-turbo, a user, the examples.
FROM ${BASE} AS runtime
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libegl1 libegl-mesa0 libgl1-mesa-dri libopengl0 libdeflate0 libisal2 libspng0 libjpeg62-turbo \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin /var/log/apt /var/log/dpkg.log \
 && groupadd --system --gid 10001 trompe \
 && useradd --system --uid 10001 --gid 10001 --home-dir /work --no-create-home --shell /usr/sbin/nologin trompe \
 && mkdir -p /work /usr/local/lib/trompe && chown 10001:10001 /work \
 && ln -s /usr/local/lib/trompe/trompe /usr/local/bin/trompe
COPY --from=build /src/examples /usr/share/trompe/examples
# Mesa's shader cache in /tmp: the root file system may be read-only (deploy/kubernetes/).
ENV XDG_CACHE_HOME=/tmp/.cache
WORKDIR /work
USER 10001:10001
EXPOSE 8080
# No curl in the image: bash's /dev/tcp asks /healthz.
HEALTHCHECK --interval=10s --timeout=3s --start-period=10s --retries=3 \
  CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /healthz HTTP/1.0\\r\\n\\r\\n' >&3 && head -n 1 <&3 | grep -q ' 200 '"]
ENTRYPOINT ["/usr/local/lib/trompe/trompe"]
CMD ["serve", "--host", "0.0.0.0", "--port", "8080"]

# Without the codec module.
FROM runtime AS slim
ARG TROMPE_COMMIT=
# CMakeLists.txt's project(VERSION), passed by docker/build-image.sh (the one place it is written).
ARG TROMPE_VERSION=
LABEL org.opencontainers.image.title="trompe-slim" \
      org.opencontainers.image.description="Trompe, a headless render service (OpenGL on Mesa llvmpipe); without Assimp" \
      org.opencontainers.image.revision="${TROMPE_COMMIT}" \
      org.opencontainers.image.version="${TROMPE_VERSION}" \
      org.opencontainers.image.licenses="Apache-2.0" \
      org.opencontainers.image.base.name="debian:12"
COPY --from=build /src/build/trompe /usr/local/lib/trompe/trompe

# The default: with the codec module (OBJ/glTF/STL meshes; PLY is read by the binary).
FROM runtime AS full
ARG TROMPE_COMMIT=
ARG TROMPE_VERSION=
USER root
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends libassimp5 \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin /var/log/apt /var/log/dpkg.log
USER 10001:10001
LABEL org.opencontainers.image.title="trompe" \
      org.opencontainers.image.description="Trompe, a headless render service (OpenGL on Mesa llvmpipe)" \
      org.opencontainers.image.revision="${TROMPE_COMMIT}" \
      org.opencontainers.image.version="${TROMPE_VERSION}" \
      org.opencontainers.image.licenses="Apache-2.0" \
      org.opencontainers.image.base.name="debian:12"
COPY --from=build /src/build/trompe /src/build/libtrompe-codecs.so /usr/local/lib/trompe/
