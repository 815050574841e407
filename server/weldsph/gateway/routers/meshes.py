"""Mesh upload for mesh workpieces (OBJ/STL/PLY), checked for a closed volume before storing."""

from __future__ import annotations

import hashlib
import io
import uuid

from fastapi import APIRouter, Depends, HTTPException, Query, Request

from ..context import Gateway, gateway, instructor
from ..models.scenarios import MeshOut

router = APIRouter(prefix="/api/meshes", tags=["meshes"])
FORMATS = ("obj", "stl", "ply")


def inspect_mesh(data: bytes, fmt: str) -> dict:
    """Facts about the mesh; raises ValueError when it does not enclose a volume."""
    import trimesh
    try:
        mesh = trimesh.load(io.BytesIO(data), file_type=fmt, force="mesh")
    except Exception as exc:
        raise ValueError(f"cannot read the {fmt} file: {exc}") from None
    if len(getattr(mesh, "faces", [])) == 0:
        raise ValueError("the file holds no triangles")
    if not mesh.is_watertight:
        raise ValueError("the mesh is not watertight (it has holes), so it encloses no volume "
                         "that could be filled with particles; close it and upload again")
    volume = float(mesh.volume)
    if not volume > 0:
        raise ValueError(f"the mesh encloses no positive volume ({volume}); check face winding")
    return {"vertices": int(len(mesh.vertices)), "faces": int(len(mesh.faces)),
            "volume_m3": volume, "bounds_m": mesh.bounds.tolist(), "watertight": True}


@router.post("", response_model=MeshOut, status_code=201,
             openapi_extra={"requestBody": {"content": {"application/octet-stream": {}},
                                            "required": True}})
async def upload_mesh(request: Request, filename: str = Query(..., max_length=200),
                      gw: Gateway = Depends(gateway), _=Depends(instructor)):
    """Upload a mesh as the raw request body (?filename=part.stl); units are metres."""
    fmt = filename.rsplit(".", 1)[-1].lower() if "." in filename else ""
    if fmt not in FORMATS:
        raise HTTPException(422, f"mesh format must be one of {', '.join(FORMATS)}")
    limit = gw.settings.max_upload_bytes
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            raise HTTPException(413, f"mesh larger than {limit} bytes")
        chunks.append(chunk)
    data = b"".join(chunks)
    try:
        info = inspect_mesh(data, fmt)
    except ValueError as exc:
        raise HTTPException(422, str(exc))
    mid = "m-" + uuid.uuid4().hex[:10]
    gw.settings.upload_dir.mkdir(parents=True, exist_ok=True)
    path = gw.settings.upload_dir / f"{mid}.{fmt}"
    path.write_bytes(data)
    return gw.store.add_mesh(mid, filename, str(path), size, hashlib.sha256(data).hexdigest(), info)


@router.get("", response_model=list[MeshOut])
def list_meshes(gw: Gateway = Depends(gateway), _=Depends(instructor)):
    return gw.store.list_meshes()
