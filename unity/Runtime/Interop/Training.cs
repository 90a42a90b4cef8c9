using System;

namespace Byoc.Interop
{
    /// <summary>A training dataset filled from the host's renders (byoc_dataset): set the rest
    /// pose, then for each sample i render Sample(i) and Add the picture.</summary>
    public sealed class DatasetBuilder : IDisposable
    {
        readonly DatasetHandle _handle;
        readonly string[] _names;

        public DatasetHandle Handle { get { return _handle; } }
        public bool IsDisposed { get { return _handle.IsClosed; } }
        public int Planned { get; private set; }
        public int BlendshapeCount { get { return _names.Length; } }
        public string[] Names { get { return (string[])_names.Clone(); } }

        DatasetBuilder(DatasetHandle h, string[] names, int planned)
        {
            _handle = h;
            _names = names;
            Planned = planned;
        }

        /// <summary>Starts a dataset for `character` with blendshapes `names`, planning `planned`
        /// (at least 10) samples. modelsDir / ortLibrary as for Tracker.Open.</summary>
        public static DatasetBuilder Create(string character, string[] names, int planned, ulong seed = 0,
            string modelsDir = null, string ortLibrary = null)
        {
            ByocLibrary.EnsureCompatible();
            if (names == null) throw new ArgumentNullException("names");
            if (planned < 0) throw new ArgumentOutOfRangeException("planned");
            IntPtr p;
            using (var n = new Utf8Array(names))
            {
                ByocLibrary.Check(ByocNative.byoc_dataset_new(Utf8.Required(character, "character"), n.Pointers, Sizes.Of(names),
                    Sizes.U(planned), seed, Utf8.Z(modelsDir), Utf8.Z(ortLibrary), out p), "byoc_dataset_new");
            }
            var h = new DatasetHandle();
            h.Adopt(p);
            return new DatasetBuilder(h, (string[])names.Clone(), planned);
        }

        /// <summary>Opens a dataset saved with Save (e.g. to rehearse on when fine-tuning); adding
        /// samples to it needs SetRest again.</summary>
        public static unsafe DatasetBuilder Load(string dir, string modelsDir = null, string ortLibrary = null)
        {
            ByocLibrary.EnsureCompatible();
            IntPtr p;
            ByocLibrary.Check(ByocNative.byoc_dataset_load(Utf8.Required(dir, "dir"), Utf8.Z(modelsDir), Utf8.Z(ortLibrary), out p), "byoc_dataset_load");
            var h = new DatasetHandle();
            h.Adopt(p);
            UIntPtr count;
            ByocLibrary.Check(ByocNative.byoc_dataset_blendshape_count(h, out count), "byoc_dataset_blendshape_count");
            var names = new string[Sizes.ToInt(count)];
            for (int i = 0; i < names.Length; i++)
            {
                UIntPtr index = Sizes.U(i);
                names[i] = Utf8.Read((buf, len, needed) => ByocNative.byoc_dataset_name(h, index, buf, len, needed), "byoc_dataset_name");
            }
            int samples = 0;
            UIntPtr s, f;
            ByocLibrary.Check(ByocNative.byoc_dataset_count(h, &s, &f), "byoc_dataset_count");
            samples = Sizes.ToInt(s);
            return new DatasetBuilder(h, names, samples);
        }

        /// <summary>Why blendshape `index` is never drawn (Sample always gives it 0): its name
        /// says it is not an expression (a visibility toggle such as Fcl_EYE_Iris_Hide, a
        /// neutral preset), as `byoc dataset` leaves such shapes out. Empty when it is drawn.</summary>
        public unsafe string LeftOutReason(int index)
        {
            UIntPtr i = Sizes.U(index);
            return Utf8.Read((buf, len, needed) => ByocNative.byoc_dataset_left_out(_handle, i, buf, len, needed), "byoc_dataset_left_out");
        }

        /// <summary>"name: why" for every blendshape that is never drawn (LeftOutReason).</summary>
        public string[] LeftOut()
        {
            var list = new System.Collections.Generic.List<string>();
            for (int i = 0; i < _names.Length; i++)
            {
                string why = LeftOutReason(i);
                if (why.Length > 0) list.Add(_names[i] + ": " + why);
            }
            return list.ToArray();
        }

        /// <summary>The coefficients to render for sample `index` (BlendshapeCount values); a
        /// blendshape of LeftOut is always 0.</summary>
        public unsafe void Sample(int index, float[] output)
        {
            fixed (float* o = output)
            {
                ByocLibrary.Check(ByocNative.byoc_dataset_sample(_handle, Sizes.U(index), o, Sizes.Of(output)), "byoc_dataset_sample");
            }
        }

        public float[] Sample(int index)
        {
            var v = new float[_names.Length];
            Sample(index, v);
            return v;
        }

        /// <summary>The character at rest, straight on, from the samples' camera (required first).</summary>
        public void SetRest(ref ByocFrame frame)
        {
            ByocLibrary.Check(ByocNative.byoc_dataset_set_rest(_handle, ref frame), "byoc_dataset_set_rest");
        }

        public void SetRest(IntPtr data, long length, int width, int height, int stride, PixelFormat format, bool bottomUp)
        {
            ByocFrame f = ByocFrame.Create(data, length, width, height, stride, format, bottomUp);
            SetRest(ref f);
        }

        /// <summary>Adds one rendered sample with the coefficients it was rendered with; true when
        /// the base model found the face. Read in the region the rest pose was read in (render
        /// from the rest pose's camera), followed from there when the face has moved out of it.</summary>
        public unsafe bool Add(ref ByocFrame frame, float[] coefficients)
        {
            uint found = 0;
            fixed (float* c = coefficients)
            {
                ByocLibrary.Check(ByocNative.byoc_dataset_add(_handle, ref frame, c, Sizes.Of(coefficients), &found), "byoc_dataset_add");
            }
            return found != 0;
        }

        public bool Add(IntPtr data, long length, int width, int height, int stride, PixelFormat format, bool bottomUp, float[] coefficients)
        {
            ByocFrame f = ByocFrame.Create(data, length, width, height, stride, format, bottomUp);
            return Add(ref f, coefficients);
        }

        /// <summary>Samples added so far and how many had a face found.</summary>
        public unsafe void Count(out int samples, out int found)
        {
            UIntPtr s, f;
            ByocLibrary.Check(ByocNative.byoc_dataset_count(_handle, &s, &f), "byoc_dataset_count");
            samples = Sizes.ToInt(s);
            found = Sizes.ToInt(f);
        }

        /// <summary>The character's geometry, after SetRest and from the same camera, so that what
        /// each blendshape does to the face is measured on its mesh (byoc_dataset_set_mesh):
        /// the vertices of the meshes the blendshapes move (those outside the picture may be left
        /// out), `screen` each one's x, y in the rest render's
        /// pixels and depth (3 per vertex; y from the bottom row when
        /// `bottomUp`, as Camera.WorldToScreenPoint gives it), `rest` its position (3 per vertex,
        /// any one space), `deltas` its motion at full weight in that space, blendshape after
        /// blendshape in this dataset's order. Returns how many blendshapes move the face.</summary>
        public unsafe int SetMesh(float[] screen, float[] rest, float[] deltas, bool bottomUp)
        {
            if (screen == null) throw new ArgumentNullException("screen");
            if (rest == null) throw new ArgumentNullException("rest");
            if (deltas == null) throw new ArgumentNullException("deltas");
            if (rest.Length % 3 != 0 || screen.Length != rest.Length)
                throw new ArgumentException("screen and rest hold 3 values per vertex each (" + screen.Length + " and " + rest.Length + ")", "rest");
            UIntPtr n;
            fixed (float* s = screen)
            fixed (float* r = rest)
            fixed (float* d = deltas)
            {
                ByocLibrary.Check(ByocNative.byoc_dataset_set_mesh(_handle, s, r, (UIntPtr)(ulong)(rest.Length / 3), d, Sizes.Of(deltas), bottomUp ? 1u : 0u, &n), "byoc_dataset_set_mesh");
            }
            return Sizes.ToInt(n);
        }

        /// <summary>Adds the face library in `dir` (`byoc faces`; the models folder's `faces`) to
        /// what training uses: other faces' renders under these blendshapes (a face of other
        /// names is read under them by what each blendshape does to the face, measured on the
        /// mesh given to SetMesh, else read from the renders, when the trainer starts). Returns
        /// how many faces were added (0 is not an error). Not saved with the dataset.</summary>
        public unsafe int AddFaceLibrary(string dir)
        {
            UIntPtr n;
            ByocLibrary.Check(ByocNative.byoc_dataset_add_face_library(_handle, Utf8.Required(dir, "dir"), &n), "byoc_dataset_add_face_library");
            return Sizes.ToInt(n);
        }

        /// <summary>Writes the dataset to a folder (`byoc train --dataset` reads it).</summary>
        public void Save(string dir)
        {
            ByocLibrary.Check(ByocNative.byoc_dataset_save(_handle, Utf8.Required(dir, "dir")), "byoc_dataset_save");
        }

        public void Dispose() { _handle.Dispose(); }
    }

    /// <summary>Adapter training stepped by the host (byoc_trainer): Step until done, then Finish.</summary>
    public sealed class Trainer : IDisposable
    {
        readonly TrainerHandle _handle;
        public TrainerHandle Handle { get { return _handle; } }
        public bool IsDisposed { get { return _handle.IsClosed; } }
        /// <summary>The last progress Step reported.</summary>
        public ByocTrainProgress Progress { get; private set; }

        Trainer(TrainerHandle h) { _handle = h; }

        public static ByocTrainOptions DefaultOptions()
        {
            ByocLibrary.EnsureCompatible();
            ByocTrainOptions o;
            ByocLibrary.Check(ByocNative.byoc_train_options_default(out o), "byoc_train_options_default");
            return o;
        }

        /// <summary>Prepares training on the dataset so far (copied: the dataset may be freed).</summary>
        public static unsafe Trainer Create(DatasetBuilder dataset, ByocTrainOptions? options = null)
        {
            ByocLibrary.EnsureCompatible();
            if (dataset == null) throw new ArgumentNullException("dataset");
            IntPtr p;
            ByocStatus s;
            if (options.HasValue)
            {
                ByocTrainOptions o = options.Value;
                s = ByocNative.byoc_trainer_new(dataset.Handle, &o, out p);
            }
            else
            {
                s = ByocNative.byoc_trainer_new(dataset.Handle, null, out p);
            }
            ByocLibrary.Check(s, "byoc_trainer_new");
            var h = new TrainerHandle();
            h.Adopt(p);
            return new Trainer(h);
        }

        /// <summary>Runs up to `epochs` epochs (call again until IsDone).</summary>
        public ByocTrainProgress Step(uint epochs = 1)
        {
            ByocTrainProgress p;
            ByocLibrary.Check(ByocNative.byoc_trainer_step(_handle, epochs, out p), "byoc_trainer_step");
            Progress = p;
            return p;
        }

        /// <summary>Ends training (early or when done): the adapter with the best validation
        /// weights, evaluated on the test split. The trainer is spent afterwards.</summary>
        public Adapter Finish()
        {
            IntPtr p;
            ByocLibrary.Check(ByocNative.byoc_trainer_finish(_handle, out p), "byoc_trainer_finish");
            return Adapter.Adopt(p);
        }

        public void Dispose() { _handle.Dispose(); }
    }
}
