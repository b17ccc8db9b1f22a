// Many copies of one mesh in one draw call. The scene keeps an undrawn object per beacon (or
// place) to pick, inspect and read back; this draws them all at once — on a software renderer
// each draw costs about the same whatever its size, so fifty arrows were fifty times one.

import { Color, InstancedMesh, type BufferGeometry, type Material, type Object3D } from "three";

export class Instances {
  private mesh: InstancedMesh;
  private readonly color = new Color();

  /** Copies of ``geometry`` drawn with ``material`` (its colour white: each copy has its own) under ``parent``. */
  constructor(
    private readonly geometry: BufferGeometry,
    private readonly material: Material,
    private readonly parent: Object3D,
    capacity = 64,
  ) {
    this.mesh = this.make(capacity);
  }

  /** One copy at each of ``objects`` (children of the same parent), coloured by ``colorOf``. */
  sync(objects: Iterable<Object3D>, colorOf: (o: Object3D) => number): void {
    const all = [...objects];
    if (all.length > this.mesh.instanceMatrix.count) {
      this.parent.remove(this.mesh);
      this.mesh.dispose();
      this.mesh = this.make(Math.max(all.length, 2 * this.mesh.instanceMatrix.count));
    }
    all.forEach((o, i) => {
      o.updateMatrix();
      this.mesh.setMatrixAt(i, o.matrix);
      this.mesh.setColorAt(i, this.color.setHex(colorOf(o)));
    });
    this.mesh.count = all.length;
    this.mesh.visible = all.length > 0; // an empty one would still compile its shader for the first frame
    this.mesh.instanceMatrix.needsUpdate = true;
    if (this.mesh.instanceColor) this.mesh.instanceColor.needsUpdate = true;
  }

  private make(capacity: number): InstancedMesh {
    const mesh = new InstancedMesh(this.geometry, this.material, capacity);
    mesh.setColorAt(0, this.color.setHex(0xffffff)); // coloured from the start: one shader for every Instances
    mesh.count = 0;
    mesh.visible = false;
    mesh.frustumCulled = false; // its bounding sphere would be that of the first copies it drew
    this.parent.add(mesh);
    return mesh;
  }
}
