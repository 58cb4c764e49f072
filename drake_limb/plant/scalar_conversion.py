"""AutoDiff copies of our diagrams, with the one thing Drake's scalar conversion leaves out.

Drake 1.51's ``MultibodyPlant.ToAutoDiffXd()`` (and so ``Diagram.ToAutoDiffXd()``) drops the joint actuators' PD
gains: ``has_controller()`` is False on the copy, so a discrete plant whose coordinates are PD-held (prescribed
coordinates, a knee rig's flexion) takes another SAP step than the float plant (measured on the DM knee rig: 1.7 N
of the lateral contact force). ``diagram_to_autodiff`` converts and sets the gains again on the copy.
"""

from __future__ import annotations


def restore_pd_gains(plant, converted_plant) -> None:
    """Set every PD-controlled joint actuator's gains of ``plant`` on its scalar-converted copy."""
    for i in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(i)
        if actuator.has_controller():
            converted_plant.get_mutable_joint_actuator(i).set_controller_gains(actuator.get_controller_gains())


def diagram_to_autodiff(diagram, plant):
    """``diagram.ToAutoDiffXd()`` with ``plant``'s PD gains restored on the converted plant (module docstring)."""
    converted = diagram.ToAutoDiffXd()
    restore_pd_gains(plant, converted.GetSubsystemByName(plant.get_name()))
    return converted
