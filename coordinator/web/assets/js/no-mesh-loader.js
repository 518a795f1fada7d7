// Stands in for three's STL and Collada loaders, which urdf-loader imports:
// the HOAP-1 URDF draws boxes only, so no mesh file is ever loaded.
class NoMeshLoader {
  constructor(manager) { this.manager = manager; }
  load(url, _onLoad, _onProgress, onError) {
    const error = new Error(`mesh ${url}: the viewer draws URDF boxes, cylinders and spheres only`);
    if (onError) onError(error); else throw error;
  }
}
export class STLLoader extends NoMeshLoader {}
export class ColladaLoader extends NoMeshLoader {}
