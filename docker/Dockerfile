# E2-VINS on any host: Debian 12 with the same `make deps` as a bare machine.
#   docker build -f docker/Dockerfile -t e2vins .
#   docker run --rm e2vins                 # runs make test
#   docker run --rm -it e2vins make demo
FROM debian:bookworm
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends make ca-certificates && rm -rf /var/lib/apt/lists/*
WORKDIR /e2vins
COPY . /e2vins
RUN make deps && make build
CMD ["make", "test"]
