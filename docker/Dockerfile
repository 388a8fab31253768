# Trompe in a container: the service on 0.0.0.0:8080, or batch renders with `trompe render`.
#   docker build -f docker/Dockerfile -t trompe .          (from the repository root)
#   docker run --rm -p 8080:8080 trompe                     (the service)
#   docker run --rm -v "$PWD:/work" trompe render /work/scene.json -o /work/out.png
# Everything comes from Debian 12 packages (scripts/install-deps.sh); nothing is fetched at run time.
# Mesa's llvmpipe renders on the CPU: no GPU or /dev/dri is needed.
FROM debian:12
WORKDIR /trompe
COPY . .
RUN bash scripts/build.sh && rm -rf /root/.cache/ccache build/CMakeFiles
EXPOSE 8080
ENTRYPOINT ["/trompe/build/trompe"]
CMD ["serve", "--host", "0.0.0.0", "--port", "8080"]
