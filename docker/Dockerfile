# Apiary on Debian 12, built with the same set-up script as the README.
#   docker build -f docker/Dockerfile -t apiary .
#   docker run --rm apiary                     # the loopback demo inside one container
# docker/compose.yaml runs the processes as separate services.
FROM debian:bookworm
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /opt/apiary
# Packages first (from the same list scripts/setup.sh installs), so that a source change
# does not reinstall them.
COPY scripts/debian-packages.txt scripts/
RUN apt-get update -qq \
 && grep -v -E '^\s*(#|$)' scripts/debian-packages.txt | xargs apt-get install -y -qq --no-install-recommends \
 && rm -rf /var/lib/apt/lists/*
COPY . /opt/apiary
RUN rm -rf build out && scripts/setup.sh && rm -rf build/CMakeFiles
ENV PATH=/opt/apiary/build/bin:$PATH
CMD ["apiary-demo", "--output", "/tmp/demo_plan.json", "--logs", "/tmp/demo-logs"]
