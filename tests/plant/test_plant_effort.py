"""The patient's effort on a grip reaches that handle's force sensor, and only that one."""

from __future__ import annotations

import pytest

from bench.errors import PlantError
from bench.plant import make_plant


def test_effort_is_read_by_its_own_force_sensor(capfd: pytest.CaptureFixture[str]) -> None:
    with make_plant("pybullet") as plant:
        assert "processing" not in capfd.readouterr().out, "URDF importer chatter on stdout"
        plant.enable_all()  # type: ignore[attr-defined]
        plant.step(300)
        rest_l, rest_r = plant.force("left"), plant.force("right")
        plant.set_patient_effort("left", 40.0, -20.0)  # type: ignore[attr-defined]
        plant.step(300)
        pulled, other = plant.force("left"), plant.force("right")
        assert pulled.fx_N - rest_l.fx_N == pytest.approx(40.0, abs=1.0)
        assert pulled.fz_N - rest_l.fz_N == pytest.approx(-20.0, abs=1.0)
        assert other.fx_N == pytest.approx(rest_r.fx_N, abs=0.5)
        plant.set_patient_effort("left", 0.0, 0.0)  # type: ignore[attr-defined]
        plant.step(300)
        assert plant.force("left").fx_N == pytest.approx(rest_l.fx_N, abs=0.5)
        with pytest.raises(PlantError, match="unknown side 'middle'"):
            plant.set_patient_effort("middle", 1.0, 0.0)  # type: ignore[attr-defined]
        plant.set_patient_effort("right", float("nan"), 1e12)  # type: ignore[attr-defined]
        plant.step(10)  # bounded, never a crash
