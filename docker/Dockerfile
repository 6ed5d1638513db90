# Apiary on Debian 12, built with the same set-up script as the README.
#   docker build -f docker/Dockerfile -t apiary .
#   docker run --rm apiary                     # the loopback demo inside one container
# docker/compose.yaml runs the processes as separate services.
FROM debian:bookworm
ENV DEBIAN_FRONTEND=noninteractive
COPY . /opt/apiary
WORKDIR /opt/apiary
RUN rm -rf build out && scripts/setup.sh && rm -rf /var/lib/apt/lists/* build/CMakeFiles
ENV PATH=/opt/apiary/build/bin:$PATH
CMD ["apiary-demo", "--output", "/tmp/demo_plan.json", "--logs", "/tmp/demo-logs"]
