"""Pinocchio models of an arm and tool: the reference the batched code is checked against."""

from __future__ import annotations

from dataclasses import dataclass

import pinocchio as pin

from pipeline.robots.model import MassSet, SerialArm, Tool
from pipeline.robots.urdf import arm_urdf


@dataclass(frozen=True)
class PinocchioArm:
    """A Pinocchio model built from :func:`arm_urdf`, with the TCP frame's id."""

    model: pin.Model
    tcp_frame: int
    flange_frame: int


def pinocchio_arm(arm: SerialArm, tool: Tool, masses: MassSet | None = None) -> PinocchioArm:
    """Build the Pinocchio model of ``arm`` carrying ``tool`` (mass set ``masses``)."""
    model = pin.buildModelFromXML(arm_urdf(arm, masses, tool))
    return PinocchioArm(model=model, tcp_frame=model.getFrameId("tcp"), flange_frame=model.getFrameId("flange"))
