# The console and the controller emulator as two services from one image.
#   SPAR_TOKEN=$(python -c "import secrets; print(secrets.token_urlsafe(16))") docker compose up
# then open http://127.0.0.1:8000/?token=$SPAR_TOKEN
services:
  emulator:
    build: .
    command: ["spar", "emulate", "--listen", "tcp://0.0.0.0:7001"]
    expose:
      - "7001"
    healthcheck:
      test: ["CMD", "python", "-c", "import socket; socket.create_connection(('127.0.0.1', 7001), 2).close()"]
      interval: 5s
      timeout: 3s
      retries: 10

  console:
    build: .
    command: ["spar", "serve", "--host", "0.0.0.0", "--port", "8000", "--robot", "tcp://emulator:7001"]
    environment:
      SPAR_TOKEN: ${SPAR_TOKEN:?set SPAR_TOKEN to the console's access token}
    ports:
      - "127.0.0.1:8000:8000"
    depends_on:
      emulator:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=2)"]
      interval: 5s
      timeout: 3s
      retries: 10
