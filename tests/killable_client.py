"""A client that is killed, not one that says goodbye: run as `python killable_client.py URL TOKEN COMMAND`.

It sends COMMAND (JSON) to URL/api/command, prints the answer as one JSON line, then sends a keepalive under
the lease every 0.2 s (as the panel does while a motion runs) until the test kills it with SIGKILL. Standard
library only, so it starts fast."""

import json
import sys
import time
import urllib.request


def post(url, token, body):
    request = urllib.request.Request(url + "/api/command", data=json.dumps(body).encode(), method="POST",
                                     headers={"Authorization": "Bearer " + token,
                                              "Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(request, timeout=5) as response:
            return json.loads(response.read())
    except urllib.error.HTTPError as error:
        return json.loads(error.read())


def main(url, token, command):
    answer = post(url, token, json.loads(command))
    print(json.dumps(answer), flush=True)
    while "lease" in answer:
        time.sleep(0.2)
        post(url, token, {"cmd": "keepalive", "lease": answer["lease"]})


if __name__ == "__main__":
    main(*sys.argv[1:4])
