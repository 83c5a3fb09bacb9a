"""The fault sites of the virtual FPGAs: every LE output bit, and the masks that fault them.

A *site* is one LE output bit. The LEs are counted layer by layer, layer 1's LE 0 first
(fixed layer: LE ``j`` of layer ``n`` is LE ``16 (n - 1) + j``; reducing layer: 16 + 8 + 4 + 2
+ 1 = 31 LEs); site ``g r + k`` is bit ``k`` of LE ``r``'s output, ``g`` the group width (1 or
3). So the fixed layer has 64 sites, the reducing layer 93. A fault mask is a ``uint8`` array of
0/1, one element per site (element ``s`` is bit ``s`` of the fault-injection gateware's
``stuck0`` / ``stuck1`` port): a site set in ``stuck0`` is held at 0, one set in ``stuck1`` at 1,
and ``stuck1`` wins where both are set (docs/artefacts.md, Fault injection).
"""

import numpy as np

from evohw.params.vfpga import get_architecture

__all__ = ["le_count", "fault_sites", "site_le", "site_name", "as_mask", "mask_of"]


def le_count(arch):
    """Number of LEs (64 fixed, 31 reducing)."""
    return sum(layer.les for layer in get_architecture(arch).layers)


def fault_sites(arch):
    """Number of LE output bits (64 fixed, 93 reducing)."""
    arch = get_architecture(arch)
    return le_count(arch) * arch.group_bits


def site_le(arch, site):
    """``(layer, index, bit)`` of a site: the LE (1-based layer, index in it) and the bit of its
    output group."""
    arch = get_architecture(arch)
    if not 0 <= site < fault_sites(arch):
        raise ValueError(f"{arch.name} site must be in 0..{fault_sites(arch) - 1}, not {site}")
    r, bit = divmod(int(site), arch.group_bits)
    for n, layer in enumerate(arch.layers, start=1):
        if r < layer.les:
            return n, r, bit
        r -= layer.les
    raise AssertionError("unreachable")


def site_name(arch, site):
    """``L2.5`` (fixed layer) or ``L2.5[1]`` (reducing layer, group bit 1)."""
    arch = get_architecture(arch)
    n, j, bit = site_le(arch, site)
    return f"L{n}.{j}" if arch.group_bits == 1 else f"L{n}.{j}[{bit}]"


def as_mask(mask, arch, what="mask"):
    """Validate a fault mask (``None``: no fault); returns a fresh ``uint8`` array of 0/1, one
    element per site. ValueError naming ``what`` on a wrong length or a value not 0/1."""
    arch = get_architecture(arch)
    n = fault_sites(arch)
    if mask is None:
        return np.zeros(n, np.uint8)
    arr = np.asarray(mask)
    if arr.shape != (n,):
        raise ValueError(f"{arch.name} {what}: expected {n} elements (one per LE output bit), "
                         f"got shape {arr.shape}")
    if arr.dtype.kind not in "biu" or ((arr != 0) & (arr != 1)).any():
        raise ValueError(f"{arch.name} {what}: expected only 0 and 1 (integers)")
    return arr.astype(np.uint8)


def mask_of(arch, sites):
    """A mask with the given sites set."""
    mask = np.zeros(fault_sites(arch), np.uint8)
    mask[list(sites)] = 1
    return mask
