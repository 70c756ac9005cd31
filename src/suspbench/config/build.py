"""Turn a validated :class:`~suspbench.config.schema.Config` into physics objects.

* ``car``: the vehicle with passive front struts and the configured rear strut (layout + network + values);
* ``passive``: the same vehicle with the ``passive`` rear layout (k_r || c_r), the paper's baseline;
* ``road``: the :class:`~suspbench.physics.road.RoadSpec` of ``road`` (the optimisation road), with the
  class resolved to Gd0 (``road.gd0`` overrides it) and ``rear_delay`` resolved to seconds;
* ``pulse``: the :class:`~suspbench.physics.road.PulseSpec` of ``pulse``; its rear delay follows
  ``road.rear_delay`` at the pulse's speed;
* ``conditions``: the ``evaluate`` list as :class:`Condition` objects (one per excitation).

Netlist errors from the physics modules are UserErrors; their paths are placed under
``suspension.network`` / ``suspension.layout``.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

from suspbench.config.schema import (
    Config,
    PulseOverride,
    RoadOverride,
    netlist_error,
)
from suspbench.errors import ConfigError, UserError
from suspbench.physics.netlist import Netlist
from suspbench.physics.positive_real import FREE_STRUT_WARNING, PositiveRealFamily
from suspbench.physics.road import ISO_CLASSES, PulseSpec, RoadSpec, resolve_delay
from suspbench.physics.vehicle import CarModel, VehicleParams, build_car, passive_car

__all__ = [
    "Condition",
    "Experiment",
    "build_experiment",
    "conditions",
    "pulse_dt",
    "pulse_for",
    "rear_strut",
    "road_class_label",
    "require_values",
    "road_for",
    "vehicle_params",
]


@dataclass(frozen=True)
class Condition:
    """One evaluation condition of ``evaluate``: a random road (RMS) or a pulse (peak-to-peak)."""

    name: str
    excitation: Literal["random", "pulse"]
    road: RoadSpec | None = None
    pulse: PulseSpec | None = None
    road_class: str | None = None  # "C", or "custom" when gd0 is given; None for a pulse
    speed_mps: float = 0.0
    dt: float | None = None  # pulse simulation step (s)


@dataclass(frozen=True)
class Experiment:
    """The physics objects of one resolved config."""

    config: Config
    vehicle: VehicleParams
    car: CarModel
    passive: CarModel
    road: RoadSpec
    pulse: PulseSpec
    pulse_dt: float
    conditions: tuple[Condition, ...] = field(default_factory=tuple)

    @property
    def network(self) -> str:
        return self.config.suspension.network_name

    @property
    def layout(self) -> str:
        return self.config.suspension.layout_name


def vehicle_params(cfg: Config) -> VehicleParams:
    return VehicleParams(**cfg.vehicle.params())


def rear_strut(cfg: Config) -> tuple[Netlist, Netlist | None, dict[str, float]]:
    """(layout netlist, network netlist or None if the layout has no 'm', the values the strut uses)."""
    sus = cfg.suspension
    try:
        layout = sus.layout_netlist()
    except UserError as err:
        raise err.with_prefix("suspension.layout") from None
    has_m = any(e.kind == "m" for e in layout.elements)
    network = None
    if has_m:
        try:
            network = sus.network_netlist()
        except UserError as err:
            raise err.with_prefix("suspension.network") from None
    names = set(layout.names) | (set(network.names) if network is not None else set())
    values = {k: v for k, v in sus.values.items() if k in names}
    return layout, network, values


def _car(cfg: Config, vehicle: VehicleParams) -> CarModel:
    layout, network, values = rear_strut(cfg)
    if isinstance(layout, PositiveRealFamily):
        if layout.static_stiffness:  # strut family with static: spring -> the car's k_r
            layout = dataclasses.replace(layout, static_stiffness=float(vehicle.kr))
        else:
            warnings.warn(FREE_STRUT_WARNING, UserWarning, stacklevel=2)
    try:
        return build_car(vehicle, layout, network, values)
    except UserError as err:
        if err.path.startswith("suspension."):
            raise
        raise netlist_error(err).with_prefix("suspension") from None


def _road_fields(cfg: Config, overrides: RoadOverride | Mapping[str, Any] | None) -> dict[str, Any]:
    merged = cfg.road.model_dump(by_alias=False)
    if overrides is not None:
        ov = (
            overrides if isinstance(overrides, RoadOverride) else RoadOverride.model_validate(dict(overrides))
        )
        merged.update({k: v for k, v in ov.model_dump(by_alias=False).items() if v is not None})
        if ov.road_class is not None and ov.gd0 is None:
            merged["gd0"] = None  # a new class replaces a gd0 inherited from the base road
    return merged


def road_for(
    cfg: Config,
    overrides: RoadOverride | Mapping[str, Any] | None = None,
    vehicle: VehicleParams | None = None,
) -> RoadSpec:
    """The RoadSpec of ``cfg.road`` with ``overrides`` (an evaluate condition's partial road) applied.

    A ``class`` in the overrides replaces an inherited ``gd0``; the rear delay is resolved at the
    resulting speed.
    """
    f = _road_fields(cfg, overrides)
    vehicle = vehicle or vehicle_params(cfg)
    gd0 = f["gd0"] if f["gd0"] is not None else ISO_CLASSES[f["road_class"]]
    return RoadSpec(
        model=f["model"],
        gd0=gd0,
        speed=f["speed"],
        coherence=f["coherence"],
        scale=f["scale"],
        n00=f["n00"],
        delay=resolve_delay(f["rear_delay"], vehicle, f["speed"]),
    )


def road_class_label(cfg: Config, overrides: RoadOverride | Mapping[str, Any] | None = None) -> str:
    """The ISO class letter of the (overridden) road, or ``custom`` when ``gd0`` is given."""
    f = _road_fields(cfg, overrides)
    return "custom" if f["gd0"] is not None else f["road_class"]


def pulse_for(
    cfg: Config,
    overrides: PulseOverride | Mapping[str, Any] | None = None,
    road_overrides: RoadOverride | Mapping[str, Any] | None = None,
    vehicle: VehicleParams | None = None,
) -> PulseSpec:
    """The PulseSpec of ``cfg.pulse`` with ``overrides``; the rear delay uses ``road.rear_delay``."""
    merged = cfg.pulse.model_dump()
    if overrides is not None:
        ov = (
            overrides
            if isinstance(overrides, PulseOverride)
            else PulseOverride.model_validate(dict(overrides))
        )
        merged.update({k: v for k, v in ov.model_dump().items() if v is not None})
    rear = _road_fields(cfg, road_overrides)["rear_delay"]
    vehicle = vehicle or vehicle_params(cfg)
    return PulseSpec(
        shape=merged["shape"],
        height=merged["height"],
        length=merged["length"],
        speed=merged["speed"],
        delay=resolve_delay(rear, vehicle, merged["speed"]),
        lead_in=merged["lead_in"],
        settle=merged["settle"],
    )


def pulse_dt(cfg: Config, overrides: PulseOverride | Mapping[str, Any] | None = None) -> float:
    if overrides is not None:
        ov = (
            overrides
            if isinstance(overrides, PulseOverride)
            else PulseOverride.model_validate(dict(overrides))
        )
        if ov.dt is not None:
            return ov.dt
    return cfg.pulse.dt


def conditions(cfg: Config, vehicle: VehicleParams | None = None) -> tuple[Condition, ...]:
    """The ``evaluate`` conditions, in order; an entry with both ``road`` and ``pulse`` gives two."""
    vehicle = vehicle or vehicle_params(cfg)
    out: list[Condition] = []
    for c in cfg.evaluate:
        if c.road is not None:
            road = road_for(cfg, c.road, vehicle)
            out.append(
                Condition(
                    c.name,
                    "random",
                    road=road,
                    road_class=road_class_label(cfg, c.road),
                    speed_mps=road.speed,
                )
            )
        if c.pulse is not None:
            pulse = pulse_for(cfg, c.pulse, c.road, vehicle)
            out.append(
                Condition(c.name, "pulse", pulse=pulse, speed_mps=pulse.speed, dt=pulse_dt(cfg, c.pulse))
            )
    return tuple(out)


def require_values(cfg: Config) -> None:
    """Raise the UserError ``suspension.values.<name>`` if an element has no value (an evaluation needs
    them all; an optimisation does not, see SuspensionConfig)."""
    from suspbench.config.quantities import KIND_DIMENSIONS, SI_UNITS

    for name, kind in cfg.suspension._missing:
        unit = SI_UNITS[KIND_DIMENSIONS[kind]]
        raise ConfigError(
            f"suspension.values.{name}", None, f"a value for element {name} ({unit}) to evaluate the strut"
        )


def build_experiment(cfg: Config) -> Experiment:
    """All physics objects of a (single-job) config."""
    vehicle = vehicle_params(cfg)
    return Experiment(
        config=cfg,
        vehicle=vehicle,
        car=_car(cfg, vehicle),
        passive=passive_car(vehicle),
        road=road_for(cfg, None, vehicle),
        pulse=pulse_for(cfg, None, None, vehicle),
        pulse_dt=cfg.pulse.dt,
        conditions=conditions(cfg, vehicle),
    )
