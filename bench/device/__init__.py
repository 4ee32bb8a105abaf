"""The device description: the machine's numbers and the patient's, from one YAML file."""

from bench.device.loader import assets_dir, load_device, load_patient, patient_files
from bench.device.model import ArmModel, Device, Patient, Range

__all__ = [
    "ArmModel",
    "Device",
    "Patient",
    "Range",
    "assets_dir",
    "load_device",
    "load_patient",
    "patient_files",
]
