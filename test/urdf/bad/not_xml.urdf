This file is plain text, not XML: a URDF parser must reject it.
