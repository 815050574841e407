"""The worker: hosts many simulation sessions on one box and serves them over Zenoh."""
