"""A fake Leap Motion service speaking leapjs's protocol v6 drives the torch: the page maps the
index finger to the torch in view space and the worker receives those poses."""

from __future__ import annotations

import numpy as np

from conftest import open_student, stats, wait_for, _server_support
from fake_leap import FakeLeapService

METRES_PER_MM = 0.0005  # DEFAULT_CALIBRATION in web/src/input/view_mapping.js


def test_leap_drives_the_torch(page, live_service):
    svc = live_service
    leap = FakeLeapService(_server_support().free_port()).start()
    try:
        s = svc.create_session(student="Linus")
        open_student(page, svc.url, f"session={s['id']}&token={s['student_token']}"
                     f"&input=leap&leap=127.0.0.1:{leap.port}")
        wait_for(lambda: stats(page)["leapFrames"] > 30, 30, what="Leap frames in the page")
        assert leap.paths[0] == "/v6.json"
        sess = svc.worker.sessions[s["id"]]
        leap.set_hand(tip_mm=[0, 200, 0], pinch=0.0)
        wait_for(lambda: sess.torch.accepted > 20, 30, what="Leap poses at the worker")
        wait_for(lambda: sess.torch.latest.arc is False, 5, what="arc off without pinch")

        cam = np.array(page.evaluate("() => __weldsph.app.view.camera.matrixWorld.elements")).reshape(4, 4).T
        to_view = np.linalg.inv(cam)

        def view_tip():
            p = np.append(np.array(sess.torch.latest.tip), 1.0)
            return (to_view @ p)[:3]

        a = wait_for(lambda: (view_tip(),) if abs(view_tip()[0]) < 1e-3 else None, 10,
                     what="torch at the calibration anchor")[0]
        leap.set_hand(tip_mm=[80, 240, -40], pinch=0.95)  # right, up, away from the user; pinch
        wait_for(lambda: sess.torch.latest.arc is True, 10, what="pinch strikes the arc")
        b = wait_for(lambda: (view_tip(),) if abs(view_tip()[0] - a[0] - 0.04) < 1e-3 else None, 10,
                     what="torch moved right on screen")[0]
        # camera-relative mapping: hand motion = view-space motion, scaled
        assert np.allclose(b - a, np.array([80, 40, -40]) * METRES_PER_MM, atol=2e-4), b - a
        axis = (to_view[:3, :3] @ np.array(sess.torch.latest.axis))
        assert np.allclose(axis, [0, -1, 0], atol=1e-3), axis  # finger down = screen down
        assert any("background" in m for m in leap.received)  # leapjs asked for background frames
    finally:
        leap.stop()
