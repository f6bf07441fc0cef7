"""CoolMoves XR ingest: BVH motion capture → `.cmdb` motion databases (docs/ingest.md)."""
